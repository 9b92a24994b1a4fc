"""The Rohrs counterexample: MRAC against unmodelled dynamics.

Rohrs, Valavani, Athans and Stein (1985) showed that the ideal MRAC law
loses stability when the plant has dynamics the design ignores. The law
is designed for the first-order nominal plant

.. math::

    \\dot y = -y + 2 u \\qquad \\left(\\frac{2}{s + 1}\\right),

while the true plant has an extra, well-damped pair of poles at
:math:`-15 \\pm 2j` (:math:`s^2 + 30 s + 229`):

.. math::

    G(s) = \\frac{2}{s + 1} \\cdot \\frac{229}{s^2 + 30 s + 229}.

Reference model :math:`3/(s + 3)`, reference input
:math:`r = 0.3 + 1.85 \\sin(16.1 t)`, classical law

.. math::

    u = k_y y + k_r r, \\quad \\dot k_y = -e y, \\quad \\dot k_r = -e r,
    \\quad e = y - y_m, \\quad k_y(0) = -0.65, \\ k_r(0) = 1.14.

**Mapping onto the paper's law** (eqs. 22, 39, 41 with n = m = p = 1,
x = y). Eq. 22 is :math:`u = -K_1 x + K_2 r`, so :math:`K_1 = -k_y` and
:math:`K_2 = k_r`. Our law integrates

.. math::

    \\dot K_1 = \\frac{P}{B} \\Gamma_x\\, e\\, y, \\qquad
    \\dot K_2 = -\\frac{P}{B} \\Gamma_r\\, e\\, r

(:math:`(B^T B)^{-1} B^T P = P / B` for scalars). The classical law is
:math:`\\dot K_1 = -\\dot k_y = e y` and :math:`\\dot K_2 = \\dot k_r =
-e r`, so it is ours exactly when :math:`P \\Gamma_x / B = P \\Gamma_r /
B = 1`. Designed on the nominal plant, B = 2 and :math:`A_m = -3`,
:math:`B_m = 3`; with Q = 12 the Lyapunov equation :math:`2 A_m P = -Q`
gives P = 2, and unit learning rates (the paper's default) make the law
the classical one, with :math:`K_1(0) = 0.65`, :math:`K_2(0) = 1.14`.
On the nominal plant the ideal gains are :math:`K_1^* = 1`
(:math:`k_y^* = -1`) and :math:`K_2^* = 1.5`.

**Why it fails.** With frozen gains the loop
:math:`y = G (k_y y + k_r r)` has the characteristic polynomial
:math:`(s+1)(s^2+30s+229) - 458 k_y`; by Routh it is stable only for
:math:`-17.03 < k_y < 0.5`, and at :math:`k_y = -17.03` its poles cross
at :math:`\\pm j\\sqrt{259} = \\pm 16.09j` -- the frequency of the
reference input. The 16.1 rad/s component of r, where the true plant
has 180 degrees of phase lag and the nominal one only 86, drives
:math:`k_y` steadily negative until the loop becomes unstable
(`stability_interval`).

All blocks are the package's (`reference_model`, `adaptive_law`, a
`control.StateSpace` plant) joined with `control.interconnect`; signals
are named as in the classical example: ``r``, ``y``, ``ym``, ``u``; the
gains are the law's states ``mrac_K1[0,0]`` (:math:`-k_y`) and
``mrac_K2[0,0]`` (:math:`k_r`), see `rohrs_gains`.

References
----------
.. [1] C. E. Rohrs, L. Valavani, M. Athans and G. Stein, "Robustness of
   continuous-time adaptive control algorithms in the presence of
   unmodeled dynamics", IEEE Trans. Automatic Control 30(9):881-889,
   1985.
.. [2] P. A. Ioannou and J. Sun, *Robust Adaptive Control*, Prentice
   Hall, 1996 (Sec. 8.1 uses the same example).
"""

import control as ct
import numpy as np

from .._validation import as_positive_scalar, as_vector
from ..blocks.law import adaptive_law
from ..sim.response import Guards, simulate
from ..blocks.gains import gain_trajectories
from ..blocks.gains import initial_state
from ..blocks.refmodel import lyapunov_matrix, reference_model

__all__ = ["ROHRS_INITIAL_GAINS", "rohrs_plant", "rohrs_reference_model",
           "rohrs_law", "rohrs_reference", "rohrs_input", "rohrs_loop",
           "simulate_rohrs", "rohrs_gains", "stability_interval",
           "rohrs_summary"]

#: Classical initial gains (k_y(0), k_r(0)).
ROHRS_INITIAL_GAINS = (-0.65, 1.14)

#: Nominal plant 2/(s+1): the law's B; the reference model 3/(s+3).
_B, _AM, _BM = 2.0, -3.0, 3.0
#: Lyapunov weight giving P = 2, so (B^T B)^{-1} B^T P = 1.
_Q = 12.0


def rohrs_plant(name="plant"):
    """Return the true plant 2/(s+1) * 229/(s^2 + 30 s + 229).

    Parameters
    ----------
    name : str, optional
        Name of the block. Default ``'plant'``.

    Returns
    -------
    control.StateSpace
        Input ``u``, output ``y``, states ``xp[0..2]``.
    """
    G = ct.tf([2.0], [1.0, 1.0]) * ct.tf([229.0], [1.0, 30.0, 229.0])
    sys = ct.tf2ss(G)
    return ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=["u"], outputs=["y"],
                 states=[f"xp[{i}]" for i in range(3)], name=name)


def rohrs_reference_model():
    """Return the reference model 3/(s+3) (input r, output ym).

    Returns
    -------
    control.StateSpace
        `mrac_control.reference_model` with Am = -3, Bm = 3; its one
        state is named ``ym``.
    """
    return reference_model(_AM, _BM, inputs=["r"], states=["ym"],
                           outputs=["ym"])


def rohrs_law(modification=None, *, initial_gains=ROHRS_INITIAL_GAINS,
              **options):
    """Return the classical Rohrs adaptive law as our `adaptive_law`.

    B = 2 (the nominal plant), P = 2 (Q = 12 for A_m = -3), unit
    learning rates: :math:`\\dot K_1 = e y`, :math:`\\dot K_2 = -e r`,
    i.e. :math:`\\dot k_y = -e y`, :math:`\\dot k_r = -e r` (see the
    module docstring for the derivation).

    Parameters
    ----------
    modification : None or Modification, optional
        Robust modification, see `adaptive_law` (e.g.
        ``mc.sigma_modification(0.2)``).
    initial_gains : (float, float), optional
        :math:`(k_y(0), k_r(0))`; default (-0.65, 1.14).
    **options
        Further keywords of `adaptive_law` (``gamma_x``, ``gamma_r``).

    Returns
    -------
    control.NonlinearIOSystem
        Named ``'mrac'``; inputs ``y, ym, r``, output ``u``.
    """
    ky0, kr0 = as_vector(initial_gains, "initial_gains", 2)
    P = lyapunov_matrix(_AM, _Q)
    return adaptive_law(_B, P, K1_0=-ky0, K2_0=kr0,
                        modification=modification, inputs=["y", "ym", "r"],
                        outputs=["u"], name="mrac", **options)


def rohrs_reference(t, offset=0.3, amplitude=1.85, frequency=16.1):
    """Return Rohrs' reference input r(t) = 0.3 + 1.85 sin(16.1 t).

    Parameters
    ----------
    t : float or array_like
        Time (s).
    offset, amplitude, frequency : float, optional
        The constant, amplitude and frequency (rad/s) of r; defaults
        Rohrs' 0.3, 1.85 and 16.1.

    Returns
    -------
    float or ndarray
        The reference at `t`.
    """
    return offset + amplitude * np.sin(frequency * np.asarray(t, dtype=float))


def rohrs_input(reference=None, name="source"):
    """Return a static block whose output ``r`` is a function of time.

    Generating r inside the loop (rather than sampling it as an input)
    gives the solver a smooth signal and the exact sine.

    Parameters
    ----------
    reference : callable, optional
        The reference r(t) for scalar t. Default `rohrs_reference`.
    name : str, optional
        Name of the block. Default ``'source'``.

    Returns
    -------
    control.NonlinearIOSystem
        No inputs, output ``r``.
    """
    reference = rohrs_reference if reference is None else reference
    if not callable(reference):
        raise TypeError(f"reference: expected a function of time, got "
                        f"{type(reference).__name__}")

    def outfcn(t, x, u, params):
        return np.array([float(reference(t))])

    return ct.nlsys(None, outfcn, inputs=0, outputs=["r"], name=name)


def rohrs_loop(modification=None, *, reference=None, **options):
    """Build the Rohrs loop from the package's blocks.

    ``control.interconnect([source, plant, refmodel, law])``, connected
    by signal name.

    Parameters
    ----------
    modification : None or Modification, optional
        Robust modification of the law, see `adaptive_law`.
    reference : callable, optional
        The reference r(t); default `rohrs_reference`.
    **options
        Passed on to `rohrs_law` (``initial_gains``, learning rates).

    Returns
    -------
    loop : control.InterconnectedSystem
        No inputs; outputs ``y, ym, u, r``.
    x0 : ndarray
        Initial state: plant and reference model at rest, the classical
        initial gains.
    """
    law = rohrs_law(modification, **options)
    plant = rohrs_plant()
    refmodel = rohrs_reference_model()
    loop = ct.interconnect([rohrs_input(reference), plant, refmodel, law],
                           inputs=[], outputs=["y", "ym", "u", "r"],
                           name="rohrs")
    return loop, initial_state(loop)


def simulate_rohrs(horizon=100.0, modification=None, *, output_spacing=0.02,
                   guards=None,
                   reference=None, method="RK45", rtol=1e-5, atol=1e-8,
                   **options):
    """Simulate the Rohrs example, reporting divergence.

    Parameters
    ----------
    horizon : float, optional
        Horizon in seconds (default 100).
    modification : None or Modification, optional
        See `adaptive_law`; e.g. ``mc.sigma_modification(0.2)``.
    output_spacing : float, optional
        Output spacing (default 0.02 s, about 20 samples per period of
        the 16.1 rad/s component of r).
    guards : mrac_control.Guards, optional
        What stops the run (see `mrac_control.simulate`). Default
        ``Guards(gain_bound=100.0, bounds={'y': 100.0})``: stop when
        :math:`|k_y|` or :math:`|k_r|` reaches 100, six times the
        frozen-gain stability limit :math:`|k_y| = 17.03`, far past the
        loss of stability, or when :math:`|y|` reaches 100 (the
        reference model's output stays below 0.65 in magnitude; this
        catches loops whose gains stay bounded while the output does
        not), raising `DivergenceError`. ``Guards(gain_bound=None,
        max_steps=None)`` lets the run go on until the state is
        non-finite or the solver fails; ``on_divergence='flag'`` returns
        a flagged response.
    reference : callable, optional
        The reference r(t); default `rohrs_reference`.
    method : str, optional
        Method of `scipy.integrate.solve_ivp`. Default ``'RK45'``.
    rtol, atol : float, optional
        Tolerances of the solver; defaults 1e-5, 1e-8
        (the divergence time agrees with rtol = 1e-6 to 0.05 s, see the
        tests).
    **options
        Other `rohrs_law` keywords (``initial_gains``, learning rates).

    Returns
    -------
    control.TimeResponseData
        Outputs ``y, ym, u, r``; states include ``mrac_K1[0,0]``
        (:math:`-k_y`) and ``mrac_K2[0,0]`` (:math:`k_r`); attributes
        ``diverged`` and ``divergence``.
    """
    horizon = as_positive_scalar(horizon, "horizon")
    output_spacing = as_positive_scalar(output_spacing, "output_spacing")
    if output_spacing > horizon:
        raise ValueError(f"output_spacing: must not exceed horizon "
                         f"({horizon}), got {output_spacing}")
    loop, x0 = rohrs_loop(modification, reference=reference, **options)
    timepts = np.linspace(0.0, horizon,
                          int(round(horizon / output_spacing)) + 1)
    if guards is None:
        guards = Guards(gain_bound=100.0, bounds={"y": 100.0})
    return simulate(loop, timepts, 0.0, x0, guards=guards, method=method,
                    rtol=rtol, atol=atol)


def rohrs_gains(response):
    """Return the classical gains k_y(t), k_r(t) of a response.

    :math:`k_y = -K_1`, :math:`k_r = K_2` (eq. 22's signs).

    Parameters
    ----------
    response : control.TimeResponseData
        A response of `simulate_rohrs`.

    Returns
    -------
    ky : ndarray
        The gain k_y at the response's times.
    kr : ndarray
        The gain k_r at the response's times.
    """
    K1, K2 = gain_trajectories(response)
    return -K1[0, 0], K2[0, 0]


def stability_interval():
    """Return the frozen-gain stability interval of k_y.

    With :math:`k_y` frozen, the loop :math:`y = G(k_y y + k_r r)` is
    stable for :math:`k_{y,\\min} < k_y < k_{y,\\max}`:
    :math:`k_{y,\\min} = -g_m`, with :math:`g_m` the gain margin of G
    (`control.stability_margins`), and :math:`k_{y,\\max} = 1/G(0)`.

    Returns
    -------
    ky_min, ky_max : float
        About -17.03 and 0.5.
    omega : float
        Frequency (rad/s) of the poles crossing at ky_min, about 16.09.
    """
    plant = rohrs_plant()
    gm, _, _, w180, _, _ = ct.stability_margins(plant)
    return -float(gm), 1.0 / float(ct.dcgain(plant)), float(w180)


def rohrs_summary(response, name=None):
    """Return peak and final values of a Rohrs response as a dict.

    Keys: ``name``, ``horizon`` (last time reached), ``diverged``,
    ``divergence_time``, ``divergence_signal``, ``peak_ky``, ``peak_kr``,
    ``peak_y`` (largest magnitudes), ``final_ky``, ``final_kr``, and
    ``rms_e_last`` (RMS of y - ym over the last 10 s reached).

    Parameters
    ----------
    response : control.TimeResponseData
        A response of `simulate_rohrs`.
    name : str, optional
        Value of the ``name`` key (e.g. the modification).

    Returns
    -------
    dict
        The keys above.
    """
    ky, kr = rohrs_gains(response)
    y = np.asarray(response.outputs[0])
    ym = np.asarray(response.outputs[1])
    t = np.asarray(response.time)
    tail = t >= t[-1] - 10.0
    divergence = getattr(response, "divergence", None)
    return {
        "name": name,
        "horizon": float(t[-1]),
        "diverged": divergence is not None,
        "divergence_time": None if divergence is None else divergence.time,
        "divergence_signal": None if divergence is None else divergence.signal,
        "peak_ky": float(np.max(np.abs(ky))),
        "peak_kr": float(np.max(np.abs(kr))),
        "peak_y": float(np.max(np.abs(y))),
        "final_ky": float(ky[-1]),
        "final_kr": float(kr[-1]),
        "rms_e_last": float(np.sqrt(np.mean((y[tail] - ym[tail]) ** 2))),
    }
