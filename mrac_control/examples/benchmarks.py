"""Linear MRAC benchmarks: satellite spin (MIMO) and a mass-spring-damper.

- `satellite_spin`: the two-axis spin-rate example of the
  documentation of Simulink Control Design's Model Reference Adaptive
  Control block, :math:`\\dot\\omega = A \\omega + u` with
  :math:`A = [[0, a], [-a, -0.5 a]]`, a = 10, and a nominal model with
  half the coupling, :math:`A_0 = [[0, 0.5 a], [-0.5 a, -0.5 a]]`; the
  reference model is decoupled, :math:`A_m = -5 I`, :math:`B_m = 5 I`.
  The law is the direct `adaptive_law` (textbook form, B = I), its
  initial gains designed on the nominal model. The controller here
  measures the rates themselves (the Simulink example's measurement
  model is left out); the reference r (two square waves) is ours.
- `mass_spring_damper`: :math:`m \\ddot y + c \\dot y + k y = u` with
  m = 1, c = 0.5, k = 2, controlled by `indirect_adaptive_law` from a
  wrong initial model (k = 1, c = 1, 1/m = 0.5), r a sum of two sines
  (persistently exciting), reference model
  :math:`\\omega_n = 2`, :math:`\\zeta = 0.7`.
- `l1_benchmark`: a second-order plant with matched uncertainty
  :math:`\\theta^T x + \\sigma`, L1 adaptive control against direct
  MRAC at the same (high) adaptation gain.
"""

import control as ct
import numpy as np

from .._validation import as_positive_scalar
from ..blocks.law import adaptive_law
from ..blocks.gains import gain_trajectories
from ..blocks.indirect import indirect_adaptive_law, indirect_gains
from ..blocks.gains import initial_state
from ..sim.response import simulate
from ..blocks.refmodel import lyapunov_matrix, reference_model
from ..kernel.jit import jitable
from ..kernel.kernel import Kernel, kernel_system
from ..kernel.layout import Layout, array, matrix, real, size, vector
from ._common import BenchmarkSummary, relative_error, window_rms
from ._sources import sine_source

__all__ = ["satellite_spin", "mass_spring_damper", "MSD_A", "MSD_B",
           "MSD_AM", "MSD_BM", "l1_benchmark", "L1_AM", "L1_B", "L1_THETA",
           "L1_SIGMA"]

MSD_A = np.array([[0.0, 1.0], [-2.0, -0.5]])
MSD_B = np.array([[0.0], [1.0]])
MSD_AM = np.array([[0.0, 1.0], [-4.0, -2.8]])
MSD_BM = np.array([[0.0], [4.0]])


def _grid(horizon, output_spacing):
    T = as_positive_scalar(horizon, "horizon")
    dt = as_positive_scalar(output_spacing, "output_spacing")
    return np.linspace(0.0, T, int(round(T / dt)) + 1)


def _state_plant(A, B, name="plant"):
    n, m = B.shape
    return ct.ss(A, B, np.eye(n), 0, inputs=[f"u[{j}]" for j in range(m)],
                 outputs=[f"x[{i}]" for i in range(n)],
                 states=[f"x[{i}]" for i in range(n)], name=name)


def satellite_spin(horizon=20.0, *, a=10.0, gamma=100.0, output_spacing=0.01,
                   **options):
    """Simulate the MIMO satellite-spin MRAC benchmark.

    Parameters
    ----------
    horizon : float, optional
        Horizon (s), default 20.
    a : float, optional
        Spin coupling a (default 10).
    gamma : float, optional
        Learning rate of K1 and K2 (default 100; P = I/10).
    output_spacing : float, optional
        Output spacing (s).
    **options
        Further keywords of `adaptive_law`.

    Returns
    -------
    response : control.TimeResponseData
        Outputs ``x[0..1]`` (omega_x, omega_y), ``xm[0..1]``,
        ``u[0..1]``, ``r[0..1]``; states include ``mrac_K1[j,i]``.
    summary : BenchmarkSummary
        Tracking-error RMS over the last half; final K1, K2 against the
        ideal :math:`K_1^* = A - A_m`, :math:`K_2^* = B_m`.
    """
    a = as_positive_scalar(a, "a")
    A = np.array([[0.0, a], [-a, -0.5 * a]])
    A0 = np.array([[0.0, 0.5 * a], [-0.5 * a, -0.5 * a]])
    Am, Bm, B = -5.0 * np.eye(2), 5.0 * np.eye(2), np.eye(2)
    settings = dict(K1_0=A0 - Am, K2_0=Bm, gamma_x=gamma, gamma_r=gamma,
                    law_form="transpose")
    settings.update(options)
    law = adaptive_law(B, lyapunov_matrix(Am, np.eye(2)), **settings)

    # r = [sign(sin(0.5 t)), sign(cos(0.3 t))]
    r = sine_source([[1.0], [1.0]], [[0.5], [0.3]], [[0.0], [np.pi / 2]],
                    square=True, outputs=["r[0]", "r[1]"])
    loop = ct.interconnect(
        [r, _state_plant(A, B),
         reference_model(Am, Bm), law], inputs=[],
        outputs=["x[0]", "x[1]", "xm[0]", "xm[1]", "u[0]", "u[1]", "r[0]",
                 "r[1]"], name="satellite")
    x0 = initial_state(loop)
    resp = simulate(loop, _grid(horizon, output_spacing), 0.0, x0, rtol=1e-6,
                    atol=1e-8)
    K1, K2 = gain_trajectories(resp)
    final = {"K1": K1[:, :, -1], "K2": K2[:, :, -1]}
    true = {"K1": A - Am, "K2": Bm}
    summary = BenchmarkSummary(
        "satellite_spin", window_rms(resp, ["x[0]", "x[1]"],
                                     ["xm[0]", "xm[1]"], (horizon / 2, horizon)),
        (horizon / 2, horizon), final, true,
        {k: relative_error(final[k], true[k]) for k in final})
    return resp, summary


def mass_spring_damper(horizon=60.0, *, gamma_A=10.0, gamma_B=10.0,
                       output_spacing=0.02,
                       **options):
    """Simulate indirect MRAC on a mass-spring-damper.

    Parameters
    ----------
    horizon : float, optional
        Horizon (s), default 60.
    gamma_A, gamma_B : float, optional
        Learning rates of the estimates (default 10).
    output_spacing : float, optional
        Output spacing (s).
    **options
        Further keywords of `indirect_adaptive_law` (``Q``, ``b_min``).

    Returns
    -------
    response : control.TimeResponseData
        Outputs ``x[0..1]``, ``xm[0..1]``, ``u[0]``, ``r[0]``,
        ``xhat[0..1]``; states include ``indirect_A_hat[i,j]``,
        ``indirect_B_hat[i,0]``.
    summary : BenchmarkSummary
        Tracking-error RMS over the last half; final estimates against
        the true A, B and the gains derived from them
        (``final['K1']``, ``final['K2']``).
    """
    law = indirect_adaptive_law(MSD_AM, MSD_BM,
                                A_0=[[0.0, 1.0], [-1.0, -1.0]],
                                B_0=[[0.0], [0.5]], gamma_A=gamma_A,
                                gamma_B=gamma_B, **options)
    source = sine_source([[1.0, 1.0]], [[0.5, 1.7]])
    loop = ct.interconnect(
        [source, _state_plant(MSD_A, MSD_B), reference_model(MSD_AM, MSD_BM),
         law], inputs=[],
        outputs=["x[0]", "x[1]", "xm[0]", "xm[1]", "u[0]", "r[0]",
                 "xhat[0]", "xhat[1]"], name="msd")
    x0 = initial_state(loop)
    resp = simulate(loop, _grid(horizon, output_spacing), 0.0, x0, rtol=1e-6,
                    atol=1e-8)
    labels = list(resp.state_labels)
    end = resp.states[:, -1]
    Ah = np.array([[end[labels.index(f"indirect_A_hat[{i},{j}]")]
                    for j in range(2)] for i in range(2)])
    Bh = np.array([[end[labels.index(f"indirect_B_hat[{i},0]")]]
                   for i in range(2)])
    K1, K2 = indirect_gains(Ah, Bh, MSD_AM, MSD_BM)
    final = {"A_hat": Ah, "B_hat": Bh, "K1": K1, "K2": K2}
    true = {"A_hat": MSD_A, "B_hat": MSD_B}
    summary = BenchmarkSummary(
        "mass_spring_damper", window_rms(resp, ["x[0]", "x[1]"],
                                         ["xm[0]", "xm[1]"], (horizon / 2, horizon)),
        (horizon / 2, horizon), final, true,
        {k: relative_error(final[k], true[k]) for k in true})
    return resp, summary


#: L1 benchmark: nominal closed loop, input, true uncertainty.
L1_AM = np.array([[0.0, 1.0], [-1.0, -1.4]])
L1_B = np.array([[0.0], [1.0]])
L1_THETA = np.array([2.0, -1.0])
L1_SIGMA = 0.5
#: The L1 benchmark plant's parameter vector: Am, b, theta and sigma.
_L1_PLANT = Layout("l1_plant", size("n"), array("Am", "n", "n"),
                   array("b", "n"), array("uncertainty", "n"),
                   real("sigma"))
_P = _L1_PLANT.slots
_static = _L1_PLANT.static


@jitable
def _l1_plant_update(t, x, u, theta, dx):
    # x' = Am x + b (u + theta'x + sigma)
    n = _static(theta, _P.n)
    Am, b = matrix(theta, _P.Am, n, n), vector(theta, _P.b, n)
    weights = vector(theta, _P.uncertainty, n)
    delta = u[0] + theta[_P.sigma]
    for i in range(n):
        delta += weights[i] * x[i]
    for i in range(n):
        acc = b[i] * delta
        for j in range(n):
            acc += Am[i, j] * x[j]
        dx[i] = acc


@jitable
def _l1_plant_output(t, x, u, theta, y):
    for i in range(x.size):
        y[i] = x[i]


def _l1_plant():
    values = dict(Am=L1_AM, b=L1_B.ravel(), uncertainty=L1_THETA,
                  sigma=L1_SIGMA)
    return kernel_system(Kernel(_l1_plant_update, _l1_plant_output,
                                _L1_PLANT.packing(lambda params, horizon:
                                                  values),
                                feedthrough=False),
                         inputs=["u[0]"], outputs=["x[0]", "x[1]"],
                         states=["x[0]", "x[1]"], name="plant")


def l1_benchmark(horizon=20.0, controller="l1", *, gamma=1000.0, lowpass=10.0,
                 bound=10.0, output_spacing=0.005, rtol=1e-6, atol=1e-8):
    """Run L1 or direct MRAC on a plant with matched uncertainty.

    Plant :math:`\\dot x = A_m x + B(u + \\theta^T x + \\sigma)` with
    `L1_AM`, `L1_B`, :math:`\\theta = [2, -1]` (open loop unstable),
    :math:`\\sigma = 0.5`; y = x[0] tracks a square wave r of period
    4 pi s. ``controller='l1'``: `mrac_control.l1_adaptive_law` with
    adaptation gain `gamma` and filter bandwidth `lowpass`;
    ``'mrac'``: `adaptive_law` (textbook form, bias feature) with every
    learning rate `gamma`, reference model :math:`(A_m, B k_g)` -- the
    same target.

    Parameters
    ----------
    horizon : float, optional
        Horizon (s). Default 20.
    controller : {'l1', 'mrac'}, optional
        The controller. Default ``'l1'``.
    gamma : float, optional
        Adaptation gain (L1) or every learning rate (MRAC), > 0.
        Default 1000.
    lowpass : float, optional
        Bandwidth (rad/s) of the L1 filter. Default 10.
    bound : float, optional
        Projection bound of the L1 estimates. Default 10.
    output_spacing : float, optional
        Output spacing (s). Default 0.005.
    rtol, atol : float, optional
        Tolerances of the solver (`scipy.integrate.solve_ivp`).

    Returns
    -------
    response : control.TimeResponseData
        Outputs ``x[0..1]``, ``u[0]``, ``r[0]`` (and ``xhat[0..1]`` for
        L1).
    summary : BenchmarkSummary
        RMS of x[0] - xm[0] over the second half, xm the reference
        model :math:`(A_m, B k_g)` (L1 tracks it only up to the
        filter's lag).
    """
    from ..blocks.l1 import l1_adaptive_law

    kg = -1.0 / float(np.linalg.solve(L1_AM, L1_B)[0, 0])
    model = reference_model(L1_AM, L1_B * kg)
    source = sine_source([[1.0]], [[0.5]], square=True)
    outputs = ["x[0]", "x[1]", "xm[0]", "xm[1]", "u[0]", "r[0]"]
    if controller == "l1":
        law = l1_adaptive_law(L1_AM, L1_B, gamma=gamma, bound=bound,
                              lowpass=lowpass)
        outputs += ["xhat[0]", "xhat[1]"]
    elif controller == "mrac":
        law = adaptive_law(L1_B, lyapunov_matrix(L1_AM, np.eye(2)),
                           K1_0=np.zeros((1, 2)), K2_0=[[kg]],
                           gamma_x=gamma, gamma_r=gamma, gamma_w=gamma,
                           features="bias", law_form="transpose")
    else:
        raise ValueError(f"controller: expected 'l1' or 'mrac', got "
                         f"{controller!r}")
    loop = ct.interconnect([source, _l1_plant(), model, law], inputs=[],
                           outputs=outputs, name="l1_benchmark")
    x0 = initial_state(loop)
    resp = simulate(loop, _grid(horizon, output_spacing), 0.0, x0, rtol=rtol,
                    atol=atol)
    summary = BenchmarkSummary(
        f"l1_benchmark/{controller}",
        window_rms(resp, ["x[0]"], ["xm[0]"], (horizon / 2, horizon)),
        (horizon / 2, horizon),
        extra={"reference_gain": kg})
    return resp, summary
