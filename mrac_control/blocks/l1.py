"""L1 adaptive control (Hovakimyan & Cao 2010, state feedback).

For a plant with matched uncertainty

.. math::

    \\dot x = A_m x + B (u + \\Theta^T x + \\sigma), \\qquad y = C x,

(A_m Hurwitz, the nominal closed loop; Theta (n x m) and sigma (m)
unknown constants in known balls), the L1 controller is three blocks
joined with `control.interconnect`:

1. the **state predictor with projection-based adaptation** (one kernel
   block), with :math:`\\tilde x = \\hat x - x`,
   :math:`\\Omega = [\\hat\\Theta^T\\; \\hat\\sigma]`,
   :math:`\\varphi = [x; 1]`:

   .. math::

       \\dot{\\hat x} &= A_m \\hat x + B (u + \\hat\\Theta^T x +
           \\hat\\sigma), \\\\
       \\dot\\Omega &= \\operatorname{Proj}(\\Omega,\\ -B^T P \\tilde x\\,
           \\varphi^T \\Gamma), \\qquad
       \\hat\\eta = \\hat\\Theta^T x + \\hat\\sigma;

   the projection keeps each row of Omega in the ball of radius
   ``bound`` (the operator of `mrac_control.blocks.modifications.Projection`,
   the same kernel function);
2. the **reference gain and sum** :math:`v = k_g r - \\hat\\eta`,
   :math:`k_g = -(C A_m^{-1} B)^{-1}` (unit DC gain from r to y);
3. the **low-pass filter** :math:`u = C(s)\\, v`, strictly proper with
   C(0) = 1 (default :math:`\\omega_c / (s + \\omega_c)`).

The filter decouples the adaptation rate from the control's bandwidth:
however large Gamma, the control only carries what C(s) passes. With
:math:`\\tilde x(0) = 0`, :math:`V = \\tilde x^T P \\tilde x +
\\operatorname{tr}(\\tilde\\Omega\\, \\tilde\\Omega^T)/\\Gamma` does not
increase, so :math:`\\|\\tilde x(t)\\| \\le \\sqrt{4 m\\, b^2 /
(\\Gamma \\lambda_\\min(P))}` (b the bound), the predictor bound of
Hovakimyan & Cao (2010), Lemma 2.1.2 in this setting.

**An unknown input gain** (Section 2.2 of the reference): for
:math:`\\dot x = A_m x + B(\\omega u + \\Theta^T x + \\sigma)` with
:math:`\\omega = \\mathrm{diag}(\\omega_j)`, each in a known
:math:`[\\omega_l, \\omega_u]` (``input_gain=`` of `l1_adaptive_law`), the
predictor also estimates :math:`\\hat\\omega`:

.. math::

    \\dot{\\hat x} &= A_m \\hat x + B (\\hat\\omega u + \\hat\\Theta^T x +
        \\hat\\sigma), \\qquad
    \\dot{\\hat\\omega}_j = \\operatorname{Proj}(\\hat\\omega_j,\\
        -\\Gamma (B^T P \\tilde x)_j u_j), \\\\
    u &= k D(s)\\, [k_g r - \\hat\\eta], \\qquad
    \\hat\\eta = \\hat\\omega u + \\hat\\Theta^T x + \\hat\\sigma,
    \\qquad D(s) = 1/s,

the projection of omega_hat being the same kernel function on the
interval (a ball about its centre), so omega_hat stays in
:math:`[\\omega_l, \\omega_u]`. For the true gain the loop's filter is
:math:`C(s) = \\omega k / (s + \\omega k)` (unit DC gain for every omega
of the set), and V gains the term :math:`\\tilde\\omega^T
\\tilde\\omega / \\Gamma`, so the bound becomes :math:`\\sqrt{m\\,(4 b^2
+ (\\omega_u - \\omega_l)^2) / (\\Gamma \\lambda_\\min(P))}`.

References
----------
.. [1] N. Hovakimyan and C. Cao, *L1 Adaptive Control Theory*, SIAM,
   2010, Ch. 2.
"""

import control as ct
import numpy as np

from ..kernel.jit import jitable
from .._validation import (as_matrix, as_positive_scalar, as_vector,
                           check_hurwitz)
from ..kernel.kernel import Kernel, kernel_system
from ..kernel.law_equations import theta_rate
from ..kernel.layout import Layout, array, flag, matrix, real, size
from .refmodel import lyapunov_matrix

__all__ = ["l1_adaptive_law", "l1_predictor", "l1_filter",
           "predictor_error_bound"]


#: The parameter vector of `l1_adaptive_law`, named as its ``params``.
L1_LAYOUT = Layout("l1", size("n"), size("m"), real("l1_gamma"),
                   real("l1_bound"), real("l1_epsilon"),
                   array("l1_Am", "n", "n"), array("l1_B", "n", "m"),
                   array("l1_P", "n", "n"), flag("l1_input_gain"),
                   real("l1_omega_l", 1.0), real("l1_omega_u", 1.0))
_L = L1_LAYOUT.slots
_static = L1_LAYOUT.static


@jitable
def _unpack(x, theta):
    n, m = _static(theta, _L.n), _static(theta, _L.m)
    Am = matrix(theta, _L.l1_Am, n, n).copy()
    B = matrix(theta, _L.l1_B, n, m).copy()
    P = matrix(theta, _L.l1_P, n, n).copy()
    xh = x[:n].copy()
    omega = x[n:n + m * (n + 1)].copy().reshape((m, n + 1))
    gain = np.ones(m)               # omega_hat: 1 where the gain is known
    if _static(theta, _L.l1_input_gain):
        gain = x[n + m * (n + 1):n + m * (n + 2)].copy()
    return n, m, Am, B, P, xh, omega, gain


@jitable
def _eta(omega, xs):
    n = xs.size
    m = omega.shape[0]
    eta = np.zeros(m)
    for j in range(m):
        acc = omega[j, n]
        for i in range(n):
            acc += omega[j, i] * xs[i]
        eta[j] = acc
    return eta


@jitable
def l1_update(t, x, u, theta, dx):
    """Write the derivative of [xhat, Omega, omega_hat] (row-major)."""
    n, m, Am, B, P, xh, omega, gain = _unpack(x, theta)
    xs = u[:n].copy()
    uc = u[n:n + m].copy()
    eta = _eta(omega, xs)
    xhdot = Am @ xh + B @ (gain * uc + eta)
    s = -(B.T @ (P @ (xh - xs)))
    phi = np.ones(n + 1)
    phi[:n] = xs
    N = n + 1
    gamma = theta[_L.l1_gamma] * np.eye(N)
    rate = np.zeros(m * N)
    # Theta row-major is the law layout with n = N, p = 0 (theta_rate)
    theta_rate(3, theta[_L.l1_bound], theta[_L.l1_epsilon], omega.ravel(), s,
               phi @ gamma, xs, gamma, N, m, 0, rate)
    rate = rate.reshape((m, N))
    for i in range(n):
        dx[i] = xhdot[i]
    for j in range(m):
        for c in range(n + 1):
            dx[n + j * (n + 1) + c] = rate[j, c]
    if _static(theta, _L.l1_input_gain):
        # omega_hat_j' = Proj(omega_hat_j, gamma s_j u_j) on [omega_l,
        # omega_u]: the ball projection in one dimension about the centre
        lo, hi = theta[_L.l1_omega_l], theta[_L.l1_omega_u]
        centre, half = (lo + hi) / 2, (hi - lo) / 2
        for j in range(m):
            out = np.zeros(1)
            theta_rate(3, half, theta[_L.l1_epsilon], gain[j:j + 1] - centre,
                       s[j:j + 1], theta[_L.l1_gamma] * uc[j:j + 1], xs,
                       theta[_L.l1_gamma] * np.eye(1), 1, 1, 0, out)
            dx[n + m * (n + 1) + j] = out[0]


@jitable
def l1_output(t, x, u, theta, y):
    """Write eta_hat (+ omega_hat u with an unknown gain), then xhat."""
    n, m, Am, B, P, xh, omega, gain = _unpack(x, theta)
    eta = _eta(omega, u[:n].copy())
    if _static(theta, _L.l1_input_gain):
        eta += gain * u[n:n + m]
    for j in range(m):
        y[j] = eta[j]
    for i in range(n):
        y[m + i] = xh[i]


def _input_gain_set(input_gain):
    """Return (omega_l, omega_u) with 0 < omega_l < omega_u."""
    pair = as_vector(input_gain, "input_gain", 2)
    if not 0 < pair[0] < pair[1]:
        raise ValueError(f"input_gain: expected (omega_l, omega_u) with "
                         f"0 < omega_l < omega_u, got {tuple(pair)}")
    return float(pair[0]), float(pair[1])


def _model(Am, B):
    """Am (Hurwitz) and B (n x m), checked."""
    Am = as_matrix(Am, "Am")
    n = Am.shape[0]
    check_hurwitz(as_matrix(Am, "Am", (n, n)), "Am")
    return Am, as_matrix(B, "B", (n, None))


def l1_predictor(Am, B, *, gamma, bound, epsilon=0.1, Q=None,
                 input_gain=None, name="predictor", info=None):
    """Return the L1 state predictor with its adaptive law.

    Inputs ``x[i]``, ``u[j]``; outputs ``eta_hat[j]``, ``xhat[i]``;
    states ``xhat[i]``, ``Omega[j,c]`` (row j = [Theta_hat[:, j]',
    sigma_hat[j]]), then ``omega_hat[j]`` with an `input_gain` set
    (starting at 1 if the set holds 1, else at its centre).
    Parameters ``l1_gamma``, ``l1_bound``, ``l1_epsilon``, ``l1_Am``,
    ``l1_B``, ``l1_P``, ``l1_input_gain``, ``l1_omega_l``,
    ``l1_omega_u``. Its `mrac_control.block_info` is `info` with
    ``predictor_bound`` (`predictor_error_bound`). See the module
    docstring.
    """
    Am, B = _model(Am, B)
    n, m = B.shape
    params = {"l1_Am": Am, "l1_B": B,
              "l1_P": lyapunov_matrix(Am, np.eye(n) if Q is None else Q),
              "l1_gamma": as_positive_scalar(gamma, "gamma"),
              "l1_bound": as_positive_scalar(bound, "bound"),
              "l1_epsilon": as_positive_scalar(epsilon, "epsilon"),
              "l1_input_gain": input_gain is not None,
              "l1_omega_l": 1.0, "l1_omega_u": 1.0}
    estimates = [f"Omega[{j},{c}]" for j in range(m) for c in range(n + 1)]
    start = np.zeros(n + len(estimates))
    if input_gain is not None:
        lo, hi = _input_gain_set(input_gain)
        params.update(l1_omega_l=lo, l1_omega_u=hi)
        estimates += [f"omega_hat[{j}]" for j in range(m)]
        start = np.concatenate([start, np.full(m, 1.0 if lo <= 1.0 <= hi
                                               else (lo + hi) / 2)])
    return kernel_system(
        Kernel(l1_update, l1_output, L1_LAYOUT.packing(None)),
        params, name=name,
        initial_state=None if input_gain is None else start,
        inputs=[f"x[{i}]" for i in range(n)] + [f"u[{j}]" for j in range(m)],
        outputs=[f"eta_hat[{j}]" for j in range(m)]
        + [f"xhat[{i}]" for i in range(n)],
        states=[f"xhat[{i}]" for i in range(n)] + estimates, gains=estimates,
        info={**(info or {}),
              "predictor_bound": predictor_error_bound(params, m)})


def l1_filter(lowpass, m, name="filter"):
    """Return the filter C(s) (m channels) as a `control.StateSpace`.

    Parameters
    ----------
    lowpass : float or control.TransferFunction or control.StateSpace
        A bandwidth :math:`\\omega_c > 0` (C(s) = omega_c/(s + omega_c))
        or a SISO strictly proper system with unit DC gain, applied to
        each channel.
    m : int
        Number of channels.

    Raises
    ------
    ValueError
        If the filter is not strictly proper, not stable, or its DC gain
        is not 1.
    """
    if np.ndim(lowpass) == 0 and not isinstance(lowpass, ct.LTI):
        wc = as_positive_scalar(lowpass, "lowpass")
        sys = ct.ss(ct.tf([wc], [1.0, wc]))
    elif isinstance(lowpass, ct.LTI) and lowpass.ninputs == lowpass.noutputs == 1:
        sys = ct.ss(lowpass)
    else:
        raise TypeError(f"lowpass: expected a bandwidth or a SISO LTI "
                        f"system, got {type(lowpass).__name__}")
    if sys.nstates == 0 or np.any(np.asarray(sys.D) != 0):
        raise ValueError("lowpass: must be strictly proper (D = 0)")
    if np.any(np.real(sys.poles()) >= 0):
        raise ValueError("lowpass: must be stable")
    if not np.isclose(float(np.real(ct.dcgain(sys))), 1.0, rtol=1e-8):
        raise ValueError(f"lowpass: must have unit DC gain, got "
                         f"{float(np.real(ct.dcgain(sys))):.6g}")
    A, Bf, Cf = (np.kron(np.eye(m), sys.A), np.kron(np.eye(m), sys.B),
                 np.kron(np.eye(m), sys.C))
    k = sys.nstates
    return ct.ss(A, Bf, Cf, 0, inputs=[f"v[{j}]" for j in range(m)],
                 outputs=[f"u[{j}]" for j in range(m)],
                 states=[f"c[{j},{i}]" for j in range(m) for i in range(k)],
                 name=name)


def l1_adaptive_law(Am, B, *, C=None, gamma=1000.0, bound=10.0,
                    lowpass=10.0, epsilon=0.1, Q=None, input_gain=None,
                    name="l1"):
    """Create the L1 adaptive controller (Hovakimyan & Cao 2010).

    .. math::

        u = C(s)\\,[k_g r - \\hat\\eta], \\quad
        \\hat\\eta = \\hat\\Theta^T x + \\hat\\sigma, \\quad
        k_g = -(C A_m^{-1} B)^{-1}

    with the predictor and projection law of the module docstring. With
    an unknown input gain (`input_gain` given, Section 2.2 of the
    reference) the plant is :math:`\\dot x = A_m x + B(\\omega u +
    \\Theta^T x + \\sigma)`, :math:`\\omega = \\mathrm{diag}(\\omega_j)`,
    each :math:`\\omega_j \\in [\\omega_l, \\omega_u]`, and

    .. math::

        u = k D(s)\\,[k_g r - \\hat\\eta], \\quad
        \\hat\\eta = \\hat\\omega u + \\hat\\Theta^T x + \\hat\\sigma,
        \\quad D(s) = 1/s, \\quad
        \\dot{\\hat\\omega}_j = \\operatorname{Proj}(\\hat\\omega_j,\\
            -\\Gamma\\, (B^T P \\tilde x)_j\\, u_j),

    so that for the true gain the loop filter is
    :math:`C(s) = \\omega k D / (1 + \\omega k D) = \\omega k / (s +
    \\omega k)`, unit DC gain for every omega in the set. The predictor
    carries :math:`\\hat\\omega u` in place of u; the projection of
    omega_hat is the smooth one of the module docstring on the interval
    (a ball of radius :math:`(\\omega_u - \\omega_l)/2` about its
    centre), so omega_hat never leaves :math:`[\\omega_l, \\omega_u]`.

    Parameters
    ----------
    Am : array_like, (n, n)
        Hurwitz desired closed-loop matrix (the plant's nominal part).
    B : array_like, (n, m)
        Input matrix.
    C : array_like, (m, n), optional
        Tracked output y = C x (as many as inputs). Default the first m
        states.
    gamma : float, optional
        Adaptation gain > 0 (default 1000: L1 is meant for fast
        adaptation).
    bound : float, optional
        Radius > 0 of the projection ball of each row of
        [Theta_hat' sigma_hat] (default 10); must contain the truth.
    lowpass : float or LTI, optional
        Bandwidth (rad/s) of C(s) = w/(s + w), or a SISO strictly
        proper filter with unit DC gain (default 10).
    epsilon : float, optional
        Boundary layer of the projection (default 0.1).
    Q : array_like, optional
        Lyapunov weight for P (default identity).
    input_gain : (float, float), optional
        The set :math:`[\\omega_l, \\omega_u]`, ``0 < omega_l <
        omega_u``, of an unknown input gain, estimated as omega_hat
        (states ``predictor_omega_hat[j]``, starting at 1 if the set
        holds 1, else at its centre). The projection's argument needs the
        true gain within the inner interval, at most
        :math:`(\\omega_u - \\omega_l) / (2\\sqrt{1 + \\varepsilon})`
        from the centre. `lowpass` is then the gain k of
        :math:`k D(s) = k / s` (a bandwidth; C(s) has bandwidth omega k).
        Default None: the gain is known, 1.
    name : str, optional
        Name of the controller (default ``'l1'``).

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``x[i]``, ``r[k]``; outputs ``u[j]``, ``eta_hat[j]``,
        ``xhat[i]``; blocks ``predictor``, ``gain`` (static
        :math:`v = k_g r - \\hat\\eta`), ``filter``. Its
        `mrac_control.block_info` has ``predictor_bound``, the bound on
        :math:`\\|\\hat x - x\\|` for :math:`\\hat x(0) = x(0)`
        (`predictor_error_bound`), and ``reference_gain``,
        :math:`k_g`. With `input_gain` the ``predictor`` also outputs
        omega_hat u in ``eta_hat`` and the ``filter`` is k/s.

    Raises
    ------
    ValueError
        For non-Hurwitz Am, bad shapes, non-positive numbers, a filter
        that is not strictly proper, stable and of unit DC gain, or a
        singular :math:`C A_m^{-1} B`; an `input_gain` that is not
        ``0 < omega_l < omega_u``, or given with a `lowpass` that is not
        a number.
    """
    Am, B = _model(Am, B)
    n, m = B.shape
    C = np.eye(m, n) if C is None else as_matrix(C, "C", (m, n))
    dc = C @ np.linalg.solve(Am, B)
    if abs(np.linalg.det(dc)) < 1e-12:
        raise ValueError("C: C Am^-1 B is singular, no reference gain")
    kg = -np.linalg.inv(dc)
    predictor = l1_predictor(Am, B, gamma=gamma, bound=bound,
                             epsilon=epsilon, Q=Q, input_gain=input_gain,
                             info={"reference_gain": kg})
    gain = ct.ss(np.zeros((0, 0)), np.zeros((0, 2 * m)), np.zeros((m, 0)),
                 np.hstack([kg, -np.eye(m)]),
                 inputs=[f"r[{k}]" for k in range(m)]
                 + [f"eta_hat[{j}]" for j in range(m)],
                 outputs=[f"v[{j}]" for j in range(m)], name="gain")
    lowpass = (l1_filter(lowpass, m) if input_gain is None
               else _integrating_filter(lowpass, m))
    law = ct.interconnect(
        [predictor, gain, lowpass],
        inputs=[f"x[{i}]" for i in range(n)] + [f"r[{k}]" for k in range(m)],
        outputs=[f"u[{j}]" for j in range(m)]
        + [f"eta_hat[{j}]" for j in range(m)]
        + [f"xhat[{i}]" for i in range(n)], name=name)
    return law


def _integrating_filter(k, m, name="filter"):
    """Return k D(s) = k/s on m channels (v[j] -> u[j])."""
    if isinstance(k, ct.LTI) or np.ndim(k) != 0:
        raise ValueError("lowpass: with an unknown input gain, expected the "
                         "gain k of k D(s) = k/s (a number)")
    k = as_positive_scalar(k, "lowpass")
    return ct.ss(np.zeros((m, m)), k * np.eye(m), np.eye(m), 0,
                 inputs=[f"v[{j}]" for j in range(m)],
                 outputs=[f"u[{j}]" for j in range(m)],
                 states=[f"c[{j},0]" for j in range(m)], name=name)


def predictor_error_bound(params, m):
    """Return the bound on the predictor error, see the module.

    .. math::

        \\|\\tilde x\\| \\le \\sqrt{\\frac{m\\,(4 b^2 + (\\omega_u -
        \\omega_l)^2)}{\\Gamma\\, \\lambda_\\min(P)}}

    with the omega term only with an unknown input gain
    (``params['l1_input_gain']``): omega_hat and omega both lie in
    :math:`[\\omega_l, \\omega_u]`.

    Parameters
    ----------
    params : dict
        The predictor's ``params`` (``l1_P``, ``l1_bound``,
        ``l1_gamma`` and, with an unknown gain, ``l1_omega_l``,
        ``l1_omega_u``).
    m : int
        Number of inputs.

    Returns
    -------
    float
        The bound, for :math:`\\hat x(0) = x(0)`.
    """
    lam = float(np.linalg.eigvalsh(params["l1_P"])[0])
    spread = (params["l1_omega_u"] - params["l1_omega_l"]
              if params.get("l1_input_gain") else 0.0)
    return float(np.sqrt(m * (4.0 * params["l1_bound"] ** 2 + spread ** 2)
                         / (params["l1_gamma"] * lam)))
