"""The frozen-gain sampled loop: is a run that looks settled stable?

A sampled adaptive loop can pass every test on its response and still
be diverging: the paper MRAC's K1[0,0] creeps past 2/Ts, after which the
error grows by a few per cent per sample from a tiny value, and the
run leaves its band only long after a 30 s horizon. The test here looks
at the loop itself at the end of a run. With the adaptive gains held at
their last values, the digital controller is linearised at zero error
and closed, through a zero-order hold and the measurement delay, around
the linearised posture-error plant at the reference's final velocities
(eq. 19). Its spectral radius says whether the error still decays.

The gains need not have stopped: the adaptation's increments are
quadratic in the error (``e x^T`` and its kin), which the frozen loop
shrinks by rho per sample, so the increments shrink by rho^2 per sample.
Continued as that geometric series, the gains' change over the final
window W samples long gives the change still to come,
``dK * q / (1 - q)`` with ``q = rho^(2 W)``. A run passes when the loop
at the gains so predicted is stable too.
"""

import math

import control as ct
import numpy as np
import scipy.linalg

from ...blocks.gains import gain_layout
from ..models.posture import linearized_plant
from ..sampled import MEASURED_POSTURE, sampled_loop

__all__ = []

#: The commands whose deviations enter the plant as -u (u = (u_b - u_a,
#: r_b - r_a), eq. 19).
_COMMANDS = ["u_a", "r_a"]


def _hold(A, B, tau):
    """Return (Phi, Gamma) of a zero-order hold over tau >= 0."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A * tau, B * tau
    E = scipy.linalg.expm(M)
    return E[:n, :n], E[:n, n:]


def frozen_loop_matrix(A, B, Ts, controller, delays=0.0):
    """Return the one-sample matrix of a sampled linear loop.

    The plant ``x' = A x + B u`` is held for `Ts`; the discrete
    controller ``z[k+1] = Ac z[k] + Bc v[k]``, ``u[k] = Cc z[k] + Dc
    v[k]`` reads ``v_i[k] = x_i(t_k - d_i Ts)`` (from the left, as
    `mrac_control.sampled_response` measures). A fractional delay
    ``d = n + theta`` reads ``Phi(tau) x[k-n-1] + Gamma(tau) u[k-n-1]``,
    ``tau = (1 - theta) Ts``. The lifted state is
    ``(x[k], ..., x[k-L], u[k-1], ..., u[k-L], z[k])``.

    Parameters
    ----------
    A, B : array_like
        Continuous plant (n x n, n x m).
    Ts : float
        Sample time > 0.
    controller : tuple of array_like
        ``(Ac, Bc, Cc, Dc)``; Ac may be 0 x 0 (a static gain Dc).
    delays : float or array_like, optional
        Delay of each measured state in samples (>= 0); default 0.

    Returns
    -------
    ndarray
        The lifted loop's matrix; its spectral radius < 1 iff the loop
        is stable.
    """
    A, B = np.atleast_2d(A).astype(float), np.atleast_2d(B).astype(float)
    n, m = B.shape
    Ac, Bc, Cc, Dc = (np.asarray(M, dtype=float) for M in controller)
    q = Ac.shape[0] if Ac.size else 0
    Ac, Bc, Cc = Ac.reshape(q, q), Bc.reshape(q, n), Cc.reshape(m, q)
    Dc = Dc.reshape(m, n)
    d = np.broadcast_to(np.asarray(delays, dtype=float), (n,))
    whole = np.floor(d + 1e-12).astype(int)
    frac = np.where(d - whole > 1e-12, d - whole, 0.0)
    L = int(max(whole + (frac > 0)))
    size = n * (L + 1) + m * L + q
    xs = [slice(n * i, n * (i + 1)) for i in range(L + 1)]
    us = [None] + [slice(n * (L + 1) + m * (i - 1), n * (L + 1) + m * i)
                   for i in range(1, L + 1)]
    zs = slice(size - q, size)
    V = np.zeros((n, size))                     # v[k] from the lifted state
    for i in range(n):
        if frac[i] == 0.0:
            V[i, xs[whole[i]]] = np.eye(n)[i]
        else:
            Phi, Gam = _hold(A, B, (1 - frac[i]) * Ts)
            V[i, xs[whole[i] + 1]] = Phi[i]
            V[i, us[whole[i] + 1]] = Gam[i]
    U = Dc @ V                                   # u[k] from the lifted state
    U[:, zs] += Cc
    Phi, Gam = _hold(A, B, Ts)
    M = np.zeros((size, size))
    M[xs[0]] = Gam @ U
    M[xs[0], xs[0]] += Phi
    for i in range(1, L + 1):
        M[xs[i], xs[i - 1]] = np.eye(n)
        M[us[i]] = U if i == 1 else 0.0
        if i > 1:
            M[us[i], us[i - 1]] = np.eye(m)
    M[zs] = Bc @ V
    M[zs, zs] += Ac
    return M


def spectral_radius(M):
    """Return max |eig(M)| (0 for an empty matrix)."""
    M = np.atleast_2d(M)
    return float(np.max(np.abs(np.linalg.eigvals(M)))) if M.size else 0.0


def predicted_gains(gains, rho, window):
    """Continue the gains' final-window change as a geometric series.

    Parameters
    ----------
    gains : array_like, (n_gains, n_samples)
        The adaptive gains at each sample of the final window.
    rho : float
        Spectral radius of the frozen loop, per sample.
    window : int
        Samples over which the change is measured (columns - 1 used).

    Returns
    -------
    ndarray
        ``K_end + (K_end - K_start) q / (1 - q)``, ``q = rho^(2 W)``;
        all infinite (where the change is not zero) when ``rho >= 1``.
    """
    gains = np.atleast_2d(np.asarray(gains, dtype=float))
    change = gains[:, -1] - gains[:, 0]
    steps = gains.shape[1] - 1
    if steps < 1:
        return gains[:, -1]
    qw = rho ** (2 * steps) if rho < 1 else 1.0
    if qw >= 1.0:
        return np.where(change == 0, gains[:, -1],
                        np.copysign(np.inf, change))
    return gains[:, -1] + change * qw / (1 - qw)


class FrozenLoop:
    """The frozen-gain loop of a scenario's sampled controller.

    Linearises the digital controller of `sampled_loop` at zero posture
    error (robots A and B at the origin, heading 0, where the posture
    error's Jacobian in robot A's posture is -I) with its gains held,
    and closes it around `linearized_plant` at the reference's
    velocities at the end of the run.
    """

    def __init__(self, scenario, Ts, controller, discretization, delay, T):
        loop = sampled_loop(scenario, Ts, controller, discretization)
        self.system = loop.controller
        self.gains = gain_layout(self.system)
        self.Ts = Ts
        labels = list(self.system.input_labels)
        self.inputs = [labels.index(s) for s in MEASURED_POSTURE]
        outs = list(self.system.output_labels)
        self.outputs = [outs.index(s) for s in _COMMANDS]
        u_b, r_b = scenario.velocities(np.array([T]))
        self.u_op = np.zeros(self.system.ninputs)
        self.u_op[labels.index("u_b")] = u_b[0]
        self.u_op[labels.index("r_b")] = r_b[0]
        refs = [i for i, s in enumerate(labels) if s.startswith("r[")]
        self.u_op[refs] = np.asarray(scenario.r, dtype=float)[:len(refs)]
        plant = linearized_plant(float(u_b[0]), float(r_b[0]))
        self.A, self.B = plant.A, plant.B
        self.delays = _posture_delays(delay)

    def radius(self, z):
        """Spectral radius of the loop with the controller at state z."""
        if not np.all(np.isfinite(z)):
            return math.inf
        lin = ct.linearize(self.system, z, self.u_op)
        keep = ~self.gains
        Ac = lin.A[np.ix_(keep, keep)]
        Bc = -lin.B[np.ix_(keep, self.inputs)]    # v = -x
        Cc = -lin.C[np.ix_(self.outputs, keep)]   # u = -(u_a, r_a)
        Dc = lin.D[np.ix_(self.outputs, self.inputs)]
        return spectral_radius(frozen_loop_matrix(
            self.A, self.B, self.Ts, (Ac, Bc, Cc, Dc), self.delays))

    def radii(self, states, window):
        """(frozen, predicted) radii from the controller's sampled states.

        Parameters
        ----------
        states : ndarray, (n_states, n_samples)
            The controller's state at each sample.
        window : int
            Samples of the final window (>= 1).
        """
        z = states[:, -1]
        rho = self.radius(z)
        if not self.gains.any() or not math.isfinite(rho):
            return rho, rho
        start = max(states.shape[1] - 1 - window, 0)
        predicted = z.copy()
        predicted[self.gains] = predicted_gains(
            states[self.gains, start:], rho, window)
        return rho, self.radius(predicted)


def _posture_delays(delay):
    """Delays (samples) of x_e, y_e, psi_e from the study's `delay`."""
    if isinstance(delay, dict):
        return np.array([float(delay.get(s, 0.0)) for s in MEASURED_POSTURE])
    return np.full(3, float(delay))
