"""Report of a reference model: poles, damping, P, decay bounds."""

from dataclasses import dataclass
from typing import Optional

import control as ct
import numpy as np
import scipy.linalg

from .._validation import (as_matrix, as_sample_time, as_square_matrix,
                          check_hurwitz, check_schur)
from .matching import IdealGains, ideal_gains
from ..blocks.refmodel import lyapunov_matrix

__all__ = ["ReferenceModelReport", "reference_model_report"]


def _num(value):
    """Format a real or complex number compactly."""
    value = complex(value)
    if abs(value.imag) < 1e-12 * max(1.0, abs(value.real)):
        return f"{value.real:.4g}"
    sign = "+" if value.imag >= 0 else "-"
    return f"{value.real:.4g}{sign}{abs(value.imag):.4g}j"


def _join(values):
    return ", ".join(_num(v) for v in values)


@dataclass(frozen=True)
class ReferenceModelReport:
    """Poles, Lyapunov matrix and decay bound of a reference model.

    Built by `reference_model_report`; the parameters are its fields.

    Parameters
    ----------
    Am : ndarray, (n, n)
        Reference-model state matrix (eq. 21).
    Q : ndarray, (n, n)
        Weight of the Lyapunov equation (eq. 32).
    poles : ndarray of complex, (n,)
        Eigenvalues of Am.
    wn : ndarray, (n,)
        Natural frequency of each pole, rad/s (`control.damp`).
    damping : ndarray, (n,)
        Damping ratio of each pole (`control.damp`).
    time_constants : ndarray, (n,)
        :math:`\\tau = -1 / \\mathrm{Re}\\,\\lambda` of each pole, s.
    P : ndarray, (n, n)
        Solution of :math:`A_m^T P + P A_m = -Q`.
    P_eigenvalues : ndarray, (n,)
        Eigenvalues of P, ascending.
    decay_rate : float
        :math:`\\alpha = \\lambda_{min}(Q) / \\lambda_{max}(P)`: along
        the reference-model error dynamics :math:`\\dot e = A_m e`,
        :math:`V = e^T P e` obeys :math:`V(t) \\le V(0) e^{-\\alpha t}`.
    decay_rate_best : float
        The best rate this V proves, the smallest generalised
        eigenvalue of :math:`(Q, P)`, i.e.
        :math:`\\lambda_{min}(P^{-1/2} Q P^{-1/2}) \\ge \\alpha`.
    matching : IdealGains or None
        The matching check against a plant, when one was given.
    dt : float or None
        Sample time of a discrete model (None: continuous). Then
        `poles` are in the z-plane, `wn`, `damping` and
        `time_constants` are those of :math:`s = \\ln z / T_s`
        (:math:`\\tau = -T_s / \\ln|z|`), P solves
        :math:`A_m^T P A_m - P = -Q`, and the decay rates are per second
        at the samples: :math:`V[k] \\le V[0] (1 - a)^k = V[0]
        e^{-\\alpha t_k}` with :math:`a = \\lambda_{min}(Q) /
        \\lambda_{max}(P)`, :math:`\\alpha = -\\ln(1 - a) / T_s`.
    """

    Am: np.ndarray
    Q: np.ndarray
    poles: np.ndarray
    wn: np.ndarray
    damping: np.ndarray
    time_constants: np.ndarray
    P: np.ndarray
    P_eigenvalues: np.ndarray
    decay_rate: float
    decay_rate_best: float
    matching: Optional[IdealGains] = None
    dt: Optional[float] = None

    @property
    def condition_number(self):
        """:math:`\\lambda_{max}(P) / \\lambda_{min}(P)`."""
        return float(self.P_eigenvalues[-1] / self.P_eigenvalues[0])

    def V_bound(self, t, V0=1.0):
        """Return the bound :math:`V(0) e^{-\\alpha t}` at times `t`.

        Parameters
        ----------
        t : float or array_like
            Times (s); for a discrete model, sample times.
        V0 : float, optional
            :math:`V(0) = e(0)^T P e(0)`. Default 1.

        Returns
        -------
        ndarray
            The bound on V at each time.
        """
        return V0 * np.exp(-self.decay_rate * np.asarray(t, dtype=float))

    def error_bound(self, t, e0_norm=1.0):
        """Return the bound on :math:`\\|e(t)\\|` implied by V.

        .. math::

            \\|e(t)\\| \\le \\sqrt{\\lambda_{max}(P)/\\lambda_{min}(P)}\\,
            \\|e(0)\\|\\, e^{-\\alpha t / 2}

        Parameters
        ----------
        t : float or array_like
            Times (s); for a discrete model, sample times.
        e0_norm : float, optional
            :math:`\\|e(0)\\|`. Default 1.

        Returns
        -------
        ndarray
            The bound on the error norm at each time.
        """
        t = np.asarray(t, dtype=float)
        return (np.sqrt(self.condition_number) * e0_norm
                * np.exp(-self.decay_rate * t / 2))

    def _rows(self):
        return [(_num(p), f"{w:.4g}", f"{z:.4g}", f"{tau:.4g}")
                for p, w, z, tau in zip(self.poles, self.wn, self.damping,
                                        self.time_constants)]

    def __str__(self):
        head = ("pole" if self.dt is None else "pole (z)", "wn [rad/s]",
                "damping", "tau [s]")
        rows = self._rows()
        width = [max(len(r[i]) for r in [head, *rows]) for i in range(4)]
        lines = [f"Reference model with {len(self.poles)} states"
                 + ("" if self.dt is None else
                    f", discrete time, Ts = {self.dt:g} s")]
        for row in [head, *rows]:
            lines.append("  " + "  ".join(c.rjust(w)
                                          for c, w in zip(row, width)))
        equation, dynamics = (("Am^T P + P Am = -Q (eq. 32)", "e' = Am e")
                              if self.dt is None else
                              ("Am^T P Am - P = -Q", "e[k+1] = Am e[k]"))
        lines += [
            f"Lyapunov matrix P of {equation}:",
            *("  [" + "  ".join(f"{v:10.4g}" for v in row) + "]"
              for row in self.P),
            f"  eig(P) = {_join(self.P_eigenvalues)}; eig(Q) = "
            f"{_join(np.linalg.eigvalsh(self.Q))}",
            f"Decay of V = e^T P e along {dynamics}: "
            f"V(t) <= V(0) exp(-alpha t)",
            (f"  alpha = lambda_min(Q)/lambda_max(P) = {self.decay_rate:.4g} "
             f"1/s" if self.dt is None else
             f"  alpha = -ln(1 - lambda_min(Q)/lambda_max(P)) / Ts = "
             f"{self.decay_rate:.4g} 1/s"),
            f"  best rate of this V, min eig(Q, P) = "
            f"{self.decay_rate_best:.4g} 1/s",
        ]
        if self.matching is not None:
            msg = self.matching.message()
            lines.append(msg[0].upper() + msg[1:])
        return "\n".join(lines)

    def _repr_markdown_(self):
        lines = [f"**Reference model** ({len(self.poles)} states)", "",
                 "| pole | wn [rad/s] | damping | tau [s] |",
                 "|---:|---:|---:|---:|"]
        lines += ["| " + " | ".join(row) + " |" for row in self._rows()]
        if self.dt is None:
            equation = ("A<sub>m</sub><sup>T</sup>P + PA<sub>m</sub> = -Q, "
                        "eq. 32")
            rate = "lambda<sub>min</sub>(Q)/lambda<sub>max</sub>(P)"
        else:
            equation = "A<sub>m</sub><sup>T</sup>PA<sub>m</sub> - P = -Q"
            rate = "-ln(1 - lambda<sub>min</sub>(Q)/lambda<sub>max</sub>(P))/Ts"
            lines.insert(1, f"Discrete time, Ts = {self.dt:g} s; poles in "
                            f"the z-plane.")
        lines += [
            "",
            f"- eig(P) = {_join(self.P_eigenvalues)} (P solves {equation})",
            f"- decay bound of V = e<sup>T</sup>Pe: alpha = {rate} = "
            f"**{self.decay_rate:.4g}** 1/s "
            f"(best for this V: {self.decay_rate_best:.4g} 1/s)",
        ]
        if self.matching is not None:
            lines.append(f"- {self.matching.message()}")
        return "\n".join(lines)


def reference_model_report(refmodel, Q=None, *, plant=None, dt=None):
    """Analyse a reference model: poles, P and the decay of V.

    .. math::

        A_m^T P + P A_m = -Q, \\qquad
        \\dot V = -e^T Q e \\le -\\alpha V, \\qquad
        \\alpha = \\frac{\\lambda_{min}(Q)}{\\lambda_{max}(P)}

    for :math:`V = e^T P e` along :math:`\\dot e = A_m e` (paper
    eqs. 28, 29 and 32 with the gain errors at zero). Damping and
    natural frequencies come from `control.damp`, P from
    `lyapunov_matrix` (`control.lyap`).

    A discrete model (a `control.StateSpace` with a sample time, e.g.
    ``reference_model(Am, Bm, dt=Ts)``, or a matrix with `dt`) is
    analysed in discrete time: poles in the z-plane, damping and time
    constants of :math:`s = \\ln z / T_s`, P from
    :math:`A_m^T P A_m - P = -Q` (`control.dlyap`) and
    :math:`V[k+1] - V[k] = -e^T Q e`, see `ReferenceModelReport`.

    Parameters
    ----------
    refmodel : control.StateSpace or array_like (n, n)
        The reference model (e.g. from `reference_model`) or its Am.
    Q : array_like, (n, n), optional
        SPD weight of the Lyapunov equation. Default identity (as in
        `create_mrac_iosystem`).
    plant : control.StateSpace, optional
        When given, the report includes `ideal_gains` of the plant
        against the model (needs `refmodel` as a StateSpace for Bm);
        it must have the model's time base.
    dt : float, optional
        Sample time of a matrix `refmodel` that is discrete; for a system
        it must agree with ``refmodel.dt``. Default: continuous, or the
        system's own time base.

    Returns
    -------
    ReferenceModelReport
        Prints as a table; renders as markdown in Jupyter.

    Raises
    ------
    ValueError
        If Am is not square and Hurwitz (Schur when discrete), Q is not
        SPD of the same size, an entry is not finite, the time bases
        disagree, or `plant` has another number of states than Am
        (the message names ``plant``).

    Examples
    --------
    >>> rep = mc.reference_model_report(np.diag([-10., -2, -50]),
    ...                                 np.diag([100., 10, 10]))
    >>> float(rep.decay_rate)
    2.0
    """
    if isinstance(refmodel, ct.StateSpace):
        sys = refmodel
        Am = as_matrix(refmodel.A, "refmodel")
        Ts = _sample_time(refmodel, dt)
    else:
        Am = as_square_matrix(refmodel, "refmodel")
        sys = None
        Ts = as_sample_time(dt, "dt")
    n = Am.shape[0]
    (check_hurwitz if Ts is None else check_schur)(Am, "refmodel")
    Q = np.eye(n) if Q is None else as_matrix(Q, "Q", shape=(n, n))
    P = lyapunov_matrix(Am, Q, dt=Ts)
    if sys is None:
        sys = ct.ss(Am, np.zeros((n, 1)), np.eye(n), np.zeros((n, 1)),
                    dt=0 if Ts is None else Ts)
    wn, zeta, poles = ct.damp(sys, doprint=False)
    poles = np.asarray(poles, dtype=complex)
    P_eig = np.linalg.eigvalsh(P)
    alpha = float(np.linalg.eigvalsh(Q).min() / P_eig.max())
    best = float(scipy.linalg.eigh(Q, P, eigvals_only=True).min())
    if Ts is None:
        time_constants = -1.0 / poles.real
    else:
        # per-step contraction a of V becomes a rate per second
        alpha, best = (_per_second(a, Ts) for a in (alpha, best))
        with np.errstate(divide="ignore"):
            time_constants = -Ts / np.log(np.abs(poles))
    matching = None
    if plant is not None:
        if not isinstance(plant, ct.StateSpace):
            raise TypeError(f"plant: expected a control.StateSpace, got "
                            f"{type(plant).__name__}")
        if not isinstance(refmodel, ct.StateSpace):
            raise TypeError("refmodel: must be a control.StateSpace (with "
                            "Bm) to check matching against a plant")
        if (Ts or 0) != (plant.dt or 0):
            raise ValueError(f"plant: must have the time base of refmodel "
                             f"(dt={Ts or 0}), got dt={plant.dt}")
        if plant.nstates != n:
            raise ValueError(f"plant: expected {n} states, as the reference "
                             f"model, got {plant.nstates}")
        matching = ideal_gains(plant.A, plant.B, Am, refmodel.B)
    return ReferenceModelReport(
        Am=Am, Q=Q, poles=poles, wn=np.asarray(wn, dtype=float),
        damping=np.asarray(zeta, dtype=float),
        time_constants=time_constants, P=P, P_eigenvalues=P_eig,
        decay_rate=alpha, decay_rate_best=best, matching=matching, dt=Ts)


def _sample_time(refmodel, dt):
    """Sample time of a model (None if continuous); `dt` must agree."""
    if refmodel.dt is True:
        raise ValueError("refmodel: discrete with an unspecified sample "
                         "time (dt=True); give it a sample time")
    own = None if not refmodel.dt else float(refmodel.dt)
    if dt is not None and as_sample_time(dt, "dt") != own:
        raise ValueError(f"dt: {dt} contradicts refmodel's dt={refmodel.dt}")
    return own


def _per_second(a, Ts):
    """Rate alpha with (1 - a)^k = exp(-alpha k Ts); inf when a >= 1."""
    return float(-np.log1p(-a) / Ts) if a < 1 else float("inf")
