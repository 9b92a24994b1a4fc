"""State-feedback design helpers shared by the baselines and matching."""

import control as ct
import numpy as np

__all__ = ["lqr_gain"]


def lqr_gain(A, B, Q, R):
    """Return the LQR gain of ``control.lqr`` with errors that name Q.

    `control.lqr` raises slycot's arithmetic errors when (A, Q) has
    unobservable modes on the imaginary axis (for example Q = 0 on an
    integrator); those become a `ValueError` naming ``Q``.
    """
    try:
        K, _, _ = ct.lqr(A, B, Q, R)
    except (ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
        raise ValueError(f"Q: the LQR problem has no stabilising solution "
                         f"for this weight (is (A, Q) detectable?): "
                         f"{' '.join(str(exc).split())}") from None
    return np.asarray(K, dtype=float)
