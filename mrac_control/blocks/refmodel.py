"""Reference model and its Lyapunov matrix (paper eqs. 21 and 32)."""

import control as ct
import numpy as np

from .._validation import (as_matrix, as_sample_time, as_square_matrix,
                          check_hurwitz, check_schur, check_spd,
                          check_system_keywords)

__all__ = ["reference_model", "lyapunov_matrix"]


def reference_model(Am, Bm, *, dt=None, **kwargs):
    """Create the reference model of an MRAC loop.

    .. math::

        \\dot x_m = A_m x_m + B_m r, \\qquad y = x_m

    (paper eq. 21). With a sample time :math:`T_s` the model is its exact
    zero-order-hold discretisation (`control.sample_system`):

    .. math::

        x_m[k+1] = e^{A_m T_s} x_m[k]
            + \\int_0^{T_s} e^{A_m \\tau}\\, d\\tau\\, B_m\\, r[k]

    Parameters
    ----------
    Am : array_like, (n, n)
        Reference-model state matrix; must be Hurwitz.
    Bm : array_like, (n, p)
        Reference-model input matrix.
    dt : float, optional
        Sample time Ts > 0 of a discrete model. Default None (or 0,
        python-control's convention): continuous time.
    **kwargs
        Passed on to `control.ss` (`name`, `inputs`, `outputs`,
        `states`, ...). The defaults are ``name='refmodel'``, inputs
        ``r[k]`` and states and outputs ``xm[i]``, the names the adaptive
        law of `adaptive_law` connects to.

    Returns
    -------
    control.StateSpace
        The model with C = I and D = 0; with `dt`, discrete-time with
        ``dt = Ts`` and the same names.

    Raises
    ------
    ValueError
        If `Am` is not square and Hurwitz (the message lists the
        offending eigenvalues), if `Bm` does not have n rows, if either
        has non-finite entries, or if `dt` is not a sample time > 0.
    """
    check_system_keywords(kwargs, reference_model)
    Am = as_square_matrix(Am, "Am")
    n = Am.shape[0]
    Bm = as_matrix(Bm, "Bm", shape=(n, None))
    check_hurwitz(Am, "Am")
    p = Bm.shape[1]
    kwargs.setdefault("name", "refmodel")
    kwargs.setdefault("inputs", [f"r[{k}]" for k in range(p)])
    kwargs.setdefault("states", [f"xm[{i}]" for i in range(n)])
    kwargs.setdefault("outputs", [f"xm[{i}]" for i in range(n)])
    Ts = as_sample_time(dt, "dt")
    model = ct.ss(Am, Bm, np.eye(n), np.zeros((n, p)), **kwargs)
    if Ts is None:
        return model
    return ct.sample_system(model, Ts, method="zoh", name=model.name)


def lyapunov_matrix(Am, Q, *, dt=None):
    """Solve the Lyapunov equation of the MRAC design.

    .. math::

        A_m^T P + P A_m = -Q

    (paper eq. 32; the paper calls it a Riccati equation, but it is
    linear in P). Solved with `control.lyap`, which uses slycot when it
    is installed. For a discrete model :math:`x_m[k+1] = A_m x_m[k] +
    \\dots` the discrete equation is solved with `control.dlyap`:

    .. math::

        A_m^T P A_m - P = -Q

    Parameters
    ----------
    Am : array_like (n, n) or control.StateSpace
        Reference-model matrix: Hurwitz (continuous) or Schur (discrete,
        all :math:`|z| < 1`); or the model itself, whose ``dt`` decides.
    Q : array_like, (n, n)
        Symmetric positive definite weight.
    dt : float or True, optional
        Marks an array `Am` as a discrete-time matrix (any sample time:
        the equation does not involve it). Default None: the time base
        of `Am` if it is a system, else continuous.

    Returns
    -------
    ndarray, (n, n)
        P, the unique symmetric positive definite solution.

    Raises
    ------
    ValueError
        If `Am` is not Hurwitz (Schur when discrete), `Q` is not
        symmetric positive definite, the shapes do not agree, or `dt`
        contradicts the time base of a system `Am`.
    """
    discrete = _is_discrete(Am, dt)
    Am = as_square_matrix(Am.A if isinstance(Am, ct.StateSpace) else Am, "Am")
    Q = as_matrix(Q, "Q", shape=Am.shape)
    check_spd(Q, "Q")
    if discrete:
        check_schur(Am, "Am")
        # control.dlyap(A, Q) solves A X A^T - X + Q = 0, so pass Am^T.
        P = ct.dlyap(Am.T, Q)
        return (P + P.T) / 2
    check_hurwitz(Am, "Am")
    # control.lyap(A, Q) solves A X + X A^T + Q = 0, so pass Am^T.
    P = ct.lyap(Am.T, Q)
    return (P + P.T) / 2


def _is_discrete(Am, dt):
    """Whether `Am` (a matrix or system) is of a discrete-time model."""
    given = None if dt is None else (dt is True or
                                     as_sample_time(dt, "dt") is not None)
    if not isinstance(Am, ct.StateSpace):
        return bool(given)
    own = ct.isdtime(Am, strict=True)
    if given is not None and given != own:
        raise ValueError(f"dt: says {'discrete' if given else 'continuous'}"
                         f" time, but Am is {'discrete' if own else 'continuous'}"
                         f"-time (dt={Am.dt})")
    return own
