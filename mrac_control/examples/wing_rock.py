"""Wing rock: a matched nonlinear uncertainty cancelled by W^T phi(x).

The roll dynamics of a slender delta wing at high angle of attack
(Monahemi & Krstic 1996; the benchmark of Chowdhary & Johnson 2010)
with state x = [theta, p] (roll angle, roll rate):

.. math::

    \\dot x = A x + B \\left(u + W^{*T} \\phi(x)\\right), \\quad
    A = \\begin{bmatrix} 0 & 1 \\\\ 0 & 0 \\end{bmatrix}, \\quad
    B = \\begin{bmatrix} 0 \\\\ 3 \\end{bmatrix},

    \\phi(x) = [1,\\ \\theta,\\ p,\\ |\\theta| p,\\ |p| p,\\ \\theta^3]^T,
    \\quad W^* = [0.8,\\ 0.2314,\\ 0.6918,\\ -0.6245,\\ 0.0095,\\ 0.0214]^T.

Reference model :math:`A_m = [[0, 1], [-4, -2]]`, :math:`B_m = [0; 4]`,
so the ideal gains are :math:`K_1^* = [4/3, 2/3]`, :math:`K_2^* = 4/3`
(the initial gains). The law is `mrac_control.adaptive_law` with Q = I,
the paper's form, :math:`\\Gamma_x = \\Gamma_r = 1`,
:math:`\\Gamma_w = 10 I`; the features reach it from a feature block
(``external_features(6)``), so every block is a kernel.

References
----------
.. [1] G. Chowdhary and E. Johnson, "Concurrent learning for
   convergence in adaptive control without persistency of excitation",
   IEEE CDC 2010, pp. 3674-3679.
.. [2] M. M. Monahemi and M. Krstic, "Control of wing rock motion using
   adaptive feedback linearization", J. Guidance, Control, and
   Dynamics 19(4):905-912, 1996.
"""

import control as ct
import numpy as np

from ..kernel.jit import jitable
from .._validation import as_positive_scalar, as_vector
from ..blocks.law import adaptive_law
from ..blocks.features import Features, external_features
from ..kernel.kernel import Kernel, kernel_system
from ..blocks.gains import initial_state
from ..kernel.layout import NO_PARAMETERS, Layout, array, real, vector
from ..sim.response import simulate
from ..blocks.refmodel import lyapunov_matrix, reference_model
from ._common import BenchmarkSummary, relative_error, time_source, window_rms
from ._sources import sine_source, step_source

__all__ = ["WING_ROCK_W_STAR", "WING_ROCK_A", "WING_ROCK_B", "WING_ROCK_AM",
           "WING_ROCK_BM", "wing_rock_phi", "wing_rock_plant",
           "wing_rock_feature_block", "wing_rock_reference", "wing_rock_loop",
           "wing_rock", "wing_rock_summary", "WING_ROCK_LEVELS",
           "WING_ROCK_STEP", "wing_rock_steps_reference", "wing_rock_steps"]

WING_ROCK_W_STAR = np.array([0.8, 0.2314, 0.6918, -0.6245, 0.0095, 0.0214])
WING_ROCK_A = np.array([[0.0, 1.0], [0.0, 0.0]])
WING_ROCK_B = np.array([[0.0], [3.0]])
WING_ROCK_AM = np.array([[0.0, 1.0], [-4.0, -2.0]])
WING_ROCK_BM = np.array([[0.0], [4.0]])
_STATES = ["theta", "p"]


def _six(value, name):
    return as_vector(value, name, 6)


#: The parameter vector of `wing_rock_plant`: the input gain (B's 3)
#: and the true weights W*.
PLANT_LAYOUT = Layout("wing_rock_plant",
                      real("wing_rock_b", WING_ROCK_B[1, 0]),
                      array("W_star", 6, check=_six))
_L = PLANT_LAYOUT.slots


@jitable
def wing_rock_phi(x, phi):
    """Write the six wing-rock features of x = [theta, p] into phi."""
    theta, p = x[0], x[1]
    phi[0] = 1.0
    phi[1] = theta
    phi[2] = p
    phi[3] = abs(theta) * p
    phi[4] = abs(p) * p
    phi[5] = theta * theta * theta


@jitable
def _plant_update(t, x, u, theta, dx):
    phi = np.zeros(6)
    wing_rock_phi(x, phi)
    W = vector(theta, _L.W_star, 6)
    delta = 0.0
    for k in range(6):
        delta += W[k] * phi[k]
    dx[0] = x[1]
    dx[1] = theta[_L.wing_rock_b] * (u[0] + delta)


@jitable
def _plant_output(t, x, u, theta, y):
    y[0] = x[0]
    y[1] = x[1]


@jitable
def _feature_output(t, x, u, theta, y):
    wing_rock_phi(u, y)


def wing_rock_plant(W_star=WING_ROCK_W_STAR, name="plant"):
    """Return the wing-rock plant (input ``u[0]``, outputs theta, p).

    Parameters
    ----------
    W_star : array_like, (6,), optional
        True weights of the uncertainty (a python-control parameter,
        ``W_star``).
    """
    params = {"W_star": as_vector(W_star, "W_star", 6)}
    return kernel_system(Kernel(_plant_update, _plant_output,
                                PLANT_LAYOUT.packing(None), feedthrough=False),
                         params, inputs=["u[0]"], outputs=_STATES,
                         states=_STATES, name=name)


def wing_rock_feature_block(name="features"):
    """Return the static block phi(theta, p) with outputs ``phi[k]``."""
    return kernel_system(Kernel(None, _feature_output,
                                NO_PARAMETERS.packing(None)),
                         inputs=_STATES,
                         outputs=[f"phi[{k}]" for k in range(6)], name=name)


def wing_rock_reference(t):
    """Return r(t) = 0.3 sin(0.4 t) + 0.2 sin(1.1 t)."""
    return 0.3 * np.sin(0.4 * t) + 0.2 * np.sin(1.1 * t)


def _reference_block(reference):
    if reference is None:
        return sine_source([[0.3, 0.2]], [[0.4, 1.1]])
    if isinstance(reference, ct.InputOutputSystem):
        return reference
    return time_source(reference)


def wing_rock_loop(features=True, *, reference=None, W_star=WING_ROCK_W_STAR,
                   **options):
    """Build the wing-rock MRAC loop from the package's blocks.

    Parameters
    ----------
    features : bool or Features, optional
        Adapt W on the six wing-rock features (True, default), run the
        same law without W (False), or use other features (e.g.
        ``mrac_control.shl(8)`` or an `mrac_control.rbf`), which then
        do not know the form of the uncertainty.
    reference : callable or control.InputOutputSystem, optional
        The reference r(t), or a block with output ``r[0]``; default the
        kernel block of `wing_rock_reference`.
    W_star : array_like, (6,), optional
        True uncertainty weights.
    **options
        Keywords of `adaptive_law` overriding the benchmark's
        (``law_form``, ``gamma_w``, ``modification``, ...).

    Returns
    -------
    loop : control.InterconnectedSystem
        No inputs; outputs theta, p, ``xm[0]``, ``xm[1]``, ``u[0]``,
        ``r[0]`` (and ``u_ad[0]`` with features).
    x0 : ndarray
        The initial state: x(0) = [0.2, 0], xm(0) = 0, the benchmark's
        initial gains.
    law : control.NonlinearIOSystem
        The adaptive law (named ``'mrac'``).
    """
    own = isinstance(features, Features)
    if not isinstance(features, bool) and not own:
        raise TypeError(f"features: expected a bool or Features, got "
                        f"{type(features).__name__}")
    P = lyapunov_matrix(WING_ROCK_AM, np.eye(2))
    settings = dict(K1_0=[[4.0 / 3.0, 2.0 / 3.0]], K2_0=[[4.0 / 3.0]],
                    gamma_x=1.0, gamma_r=1.0, law_form="paper", name="mrac")
    inputs = _STATES + ["xm[0]", "xm[1]", "r[0]"]
    if own:
        settings.update(features=features, gamma_w=10.0)
    elif features:
        settings.update(features=external_features(6), gamma_w=10.0)
        inputs += [f"phi[{k}]" for k in range(6)]
    settings.update(options)
    if settings.get("adapt_input"):
        inputs.append("adapt")
    law = adaptive_law(WING_ROCK_B, P, inputs=inputs, **settings)
    blocks = [_reference_block(reference),
              wing_rock_plant(W_star), reference_model(WING_ROCK_AM,
                                                       WING_ROCK_BM), law]
    outputs = _STATES + ["xm[0]", "xm[1]", "u[0]", "r[0]"]
    if features is True:
        blocks.append(wing_rock_feature_block())
    if own or features:
        outputs.append("u_ad[0]")
    loop = ct.interconnect(blocks, inputs=[], outputs=outputs,
                           name="wing_rock")
    x0 = initial_state(loop, {"plant": [0.2, 0.0]})
    return loop, x0, law


def wing_rock(horizon=40.0, features=True, *, output_spacing=0.01, rtol=1e-6,
              atol=1e-8, reference=None, **options):
    """Simulate the wing-rock benchmark.

    Parameters
    ----------
    horizon : float, optional
        Horizon (s), default 40.
    features : bool, optional
        With (default) or without the adaptive term W^T phi.
    output_spacing : float, optional
        Output spacing (s).
    rtol, atol : float, optional
        `scipy.integrate.solve_ivp` tolerances (RK45).
    reference : callable, optional
        r(t); default ``0.3 sin(0.4 t) + 0.2 sin(1.1 t)``.
    **options
        Keywords of `adaptive_law` (see `wing_rock_loop`).

    Returns
    -------
    response : control.TimeResponseData
        Outputs theta, p, ``xm[0]``, ``xm[1]``, ``u[0]``, ``r[0]``
        (``u_ad[0]``); states include ``mrac_W[k,0]``.
    summary : BenchmarkSummary
        See `wing_rock_summary` (window 20-40 s, or the last half).
    """
    horizon = as_positive_scalar(horizon, "horizon")
    output_spacing = as_positive_scalar(output_spacing, "output_spacing")
    loop, x0, _ = wing_rock_loop(features, reference=reference, **options)
    timepts = np.linspace(0.0, horizon,
                          int(round(horizon / output_spacing)) + 1)
    response = simulate(loop, timepts, 0.0, x0, rtol=rtol, atol=atol)
    name = "wing_rock/" + (features.kind if isinstance(features, Features)
                           else "features" if features else "no features")
    return response, wing_rock_summary(response, name)


def wing_rock_summary(response, name="wing_rock", window=None):
    """Return the tracking-error RMS and the final W of a response.

    ``window`` defaults to (horizon/2, horizon) (20-40 s for the
    benchmark). The
    error is :math:`\\|x - x_m\\|`; ``final['W']`` and
    ``relative_error['W']`` (against `WING_ROCK_W_STAR`) are present
    when the law adapts W.
    """
    horizon = float(response.time[-1])
    window = (horizon / 2.0, horizon) if window is None else tuple(window)
    rms = window_rms(response, _STATES, ["xm[0]", "xm[1]"], window)
    labels = [f"mrac_W[{k},0]" for k in range(6)]
    final, true, rel = {}, {}, {}
    if (all(label in response.state_labels for label in labels)
            and "mrac_W[6,0]" not in response.state_labels
            and "mrac_V[0,0]" not in response.state_labels):
        W = np.array([response.states[response.state_labels.index(label)][-1]
                      for label in labels])
        final["W"], true["W"] = W, WING_ROCK_W_STAR
        rel["W"] = relative_error(W, WING_ROCK_W_STAR)
    return BenchmarkSummary(name, rms, window, final, true, rel)


#: Levels of the step reference (one every `WING_ROCK_STEP` seconds).
WING_ROCK_LEVELS = (0.0, 0.6, -0.4, 1.0, -0.8, 0.3, -1.0, 0.8)
WING_ROCK_STEP = 5.0


def wing_rock_steps_reference(t):
    """Return the piecewise-constant r(t) of `wing_rock_steps`."""
    k = int(np.floor(float(t) / WING_ROCK_STEP)) % len(WING_ROCK_LEVELS)
    return WING_ROCK_LEVELS[k]


def wing_rock_steps(horizon=40.0, concurrent=True, *, size=10, sample_time=0.2,
                    cl_gain=1.0, output_spacing=0.01, rtol=1e-6, atol=1e-8,
                    **options):
    """Wing rock on a step reference, plain law or concurrent learning.

    The plant, law and settings of `wing_rock`, r piecewise constant
    (`WING_ROCK_LEVELS`, a new level every 5 s): not persistently
    exciting, so the plain law's W stops short of W*. With
    ``concurrent=True`` the law adds the history-stack term of
    `mrac_control.blocks.concurrent` (nominal A known, so the stack corrects
    W), recorded by `mrac_control.simulate`.

    Parameters
    ----------
    horizon : float, optional
        Horizon (s), default 40.
    concurrent : bool, optional
        With (default) or without concurrent learning.
    size, sample_time, cl_gain : optional
        Stack size, recording interval (s) and weight of the stack's
        term (see `mrac_control.concurrent_learning`).
    output_spacing, rtol, atol : float, optional
        Output spacing and solver tolerances.
    **options
        Keywords of `adaptive_law`.

    Returns
    -------
    response : control.TimeResponseData
        As `wing_rock`; with concurrent learning the attribute
        ``history`` holds the final stack.
    summary : BenchmarkSummary
        ``relative_error['W']`` is :math:`\\|W - W^*\\| / \\|W^*\\|` at the
        horizon.
    """
    from ..blocks.concurrent import concurrent_learning
    from ..sim.history import concurrent_response

    horizon = as_positive_scalar(horizon, "horizon")
    spacing = as_positive_scalar(output_spacing, "output_spacing")
    timepts = np.linspace(0.0, horizon, int(round(horizon / spacing))
                          + 1)
    kwargs = {"solve_ivp_kwargs": {"rtol": rtol, "atol": atol}}
    if concurrent:
        options["concurrent_learning"] = concurrent_learning(
            size, sample_time=sample_time, gain=cl_gain, A=WING_ROCK_A)
    loop, x0, law = wing_rock_loop(
        True, reference=step_source(WING_ROCK_STEP, WING_ROCK_LEVELS),
        **options)
    if concurrent:
        response = concurrent_response(loop, timepts, 0.0, x0, law=law.name,
                                       **kwargs)
    else:
        response = simulate(loop, timepts, 0.0, x0, rtol=rtol, atol=atol)
    name = "wing_rock_steps/" + ("concurrent" if concurrent else "plain")
    return response, wing_rock_summary(response, name)
