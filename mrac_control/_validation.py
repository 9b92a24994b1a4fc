"""Argument checks shared by the public factories.

Every check raises a `ValueError` or `TypeError` whose message starts with
the name of the offending argument, so that a user sees at once which
input was wrong and why.
"""

import difflib
import inspect
import math
import numbers

import numpy as np

__all__ = [
    "as_matrix", "as_square_matrix", "as_vector", "as_positive_scalar",
    "as_poles", "as_weight", "check_hurwitz", "check_spd",
    "check_full_column_rank", "as_learning_rate", "lookup",
    "check_keywords", "keywords_of", "refuse_timebase", "as_solver_method",
    "as_tolerance", "as_budget", "as_positive_int", "ndim_of",
    "as_positive_pair", "as_finite_scalar", "as_sample_vector",
    "MAX_MEASUREMENT",
    "as_real_list",
    "as_sample_time", "check_schur", "check_continuous", "check_discrete",
    "check_system_keywords", "SYSTEM_KEYWORDS",
]

#: Largest magnitude of a matrix, vector or scalar argument: the laws
#: multiply entries (B^T B, e x^T, x^T P x), and beyond about 1e154 a
#: product overflows (or, for an inverse, underflows) without a warning.
MAX_ENTRY = 1e150
#: Smallest magnitude of a non-zero entry, for the same reason (a radius
#: of 1e-200 m squares its yaw rate to inf; a weight of 5e-324 halves
#: to 0).
MIN_ENTRY = 1e-150

#: Methods of `scipy.integrate.solve_ivp` accepted by name.
SOLVE_IVP_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")


def _as_real_array(value, name, kind):
    """Convert to a float array; reject non-numbers and complex values."""
    if value is None:
        raise TypeError(f"{name}: expected a {kind}, got None")
    try:
        arr = np.asarray(value)
        if np.iscomplexobj(arr):
            if np.any(np.imag(arr) != 0):
                raise ValueError(f"{name}: must be real, got complex entries")
            arr = np.real(arr)
        return np.array(arr, dtype=float)
    except (TypeError, ValueError) as exc:
        if str(exc).startswith(f"{name}:"):
            raise
        raise TypeError(f"{name}: expected a numeric {kind} ({exc})") from None


def as_matrix(value, name, shape=None):
    """Return `value` as a finite 2D float array (of `shape`).

    Scalars become 1x1 matrices and 1D sequences become row vectors only
    when `shape` asks for one row; `None` entries in `shape` are free.
    """
    mat = _as_real_array(value, name, "matrix")
    if mat.ndim == 0:
        mat = mat.reshape(1, 1)
    elif mat.ndim == 1 and shape is not None and shape[0] == 1:
        mat = mat.reshape(1, -1)
    elif mat.ndim == 1 and shape is not None and shape[1] == 1:
        mat = mat.reshape(-1, 1)
    if mat.ndim != 2:
        raise ValueError(f"{name}: expected a 2D matrix, got an array "
                         f"with {mat.ndim} dimensions")
    if shape is not None:
        want = tuple(mat.shape[i] if s is None else s
                     for i, s in enumerate(shape))
        if mat.shape != want:
            shown = "x".join("?" if s is None else str(s) for s in shape)
            raise ValueError(f"{name}: expected shape {shown}, got "
                             f"{mat.shape[0]}x{mat.shape[1]}")
    if mat.shape[0] == 0 or mat.shape[1] == 0:
        side = "row" if mat.shape[0] == 0 else "column"
        raise ValueError(f"{name}: must have at least one {side}, got shape "
                         f"{mat.shape[0]}x{mat.shape[1]}")
    if not np.all(np.isfinite(mat)):
        raise ValueError(f"{name}: has non-finite entries (NaN or inf)")
    _check_magnitude(mat, name)
    return mat


def _check_magnitude(arr, name):
    size = np.abs(arr[arr != 0])
    if size.size and size.max() > MAX_ENTRY:
        raise ValueError(f"{name}: an entry of magnitude {size.max():.3g} "
                         f"is above {MAX_ENTRY:.0e}; products of such "
                         f"entries overflow -- rescale the problem")
    if size.size and size.min() < MIN_ENTRY:
        raise ValueError(f"{name}: an entry of magnitude {size.min():.3g} "
                         f"is below {MIN_ENTRY:.0e} (and not 0); products "
                         f"of such entries underflow -- rescale the problem")


def as_square_matrix(value, name, size=None):
    """Return `value` as a finite square float matrix."""
    mat = as_matrix(value, name, None if size is None else (size, size))
    if mat.shape[0] != mat.shape[1]:
        raise ValueError(f"{name}: must be square, got "
                         f"{mat.shape[0]}x{mat.shape[1]}")
    return mat


def as_vector(value, name, size=None):
    """Return `value` as a finite 1D float array (of `size`)."""
    vec = np.atleast_1d(_as_real_array(value, name, "vector"))
    if vec.ndim != 1:
        raise ValueError(f"{name}: expected a 1D vector, got an array "
                         f"with {vec.ndim} dimensions")
    if size is not None and vec.size != size:
        raise ValueError(f"{name}: expected {size} entries, got {vec.size}")
    if not np.all(np.isfinite(vec)):
        raise ValueError(f"{name}: has non-finite entries (NaN or inf)")
    _check_magnitude(vec, name)
    return vec


def as_positive_scalar(value, name, allow_zero=False):
    """Return `value` as a finite float that is > 0 (or >= 0)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a real number, got "
                        f"{type(value).__name__}")
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"{name}: must be finite, got {value}")
    if value < 0 or (value == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name}: must be {bound}, got {value}")
    _check_magnitude(np.array([value]), name)
    return value


def as_finite_scalar(value, name):
    """Return `value` as a finite float (any sign; bools refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a real number, got "
                        f"{type(value).__name__} {value!r}")
    try:
        value = float(value)
    except OverflowError:
        raise ValueError(f"{name}: too large for a float") from None
    if not math.isfinite(value):
        raise ValueError(f"{name}: must be finite, got {value}")
    return value


#: Largest magnitude of a measurement handed to a controller's step
#: (`as_sample_vector`): 1e9 m is 25 times round the Earth, 1e9 rad 1.6e8
#: turns, 1e9 m/s three times the speed of light; below it float64 still
#: resolves 1.2e-7 (m or rad), beyond it a posture error and its command
#: are meaningless (a posture of 1e200 gave commands of 1e200).
MAX_MEASUREMENT = 1e9


def as_sample_vector(value, name, size, bound=MAX_MEASUREMENT):
    """Return a measurement of `size` finite floats, cheaply.

    For values read once per sample (a controller's step), where
    `as_vector` (about ten microseconds) would add a third to the step:
    one `numpy.asarray`, a shape check and one bound check: every entry
    finite and of magnitude at most `bound` (`MAX_MEASUREMENT`; None:
    finite only).
    """
    if value is None:
        raise TypeError(f"{name}: expected {size} numbers, got None")
    try:
        vec = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: expected {size} numbers ({exc})") from None
    if vec.shape != (size,):
        raise ValueError(f"{name}: expected {size} entries, got an array "
                         f"of shape {vec.shape}")
    if not np.isfinite(vec).all():
        raise ValueError(f"{name}: has non-finite entries (NaN or inf), "
                         f"got {vec.tolist()}")
    if bound is not None and not (np.abs(vec) <= bound).all():
        raise ValueError(f"{name}: an entry of magnitude "
                         f"{np.abs(vec).max():.3g} is above {bound:.0e} "
                         f"(m, rad, m/s or rad/s), got {vec.tolist()}; "
                         f"beyond it the posture error and the commands "
                         f"mean nothing -- measure in a local frame")
    return vec


def as_real_list(value, name, size=None):
    """Return a list of real numbers read from a file as a float vector.

    Stricter than `as_vector`, for values parsed from JSON: `value` must
    be a list or tuple whose entries are ints or floats, so that ``"1"``
    and ``true`` are refused instead of read as 1.0.
    """
    if not isinstance(value, (list, tuple)):
        raise TypeError(f"{name}: expected a list of numbers, got "
                        f"{type(value).__name__}")
    for i, entry in enumerate(value):
        if isinstance(entry, bool) or not isinstance(entry, numbers.Real):
            raise TypeError(f"{name}[{i}]: expected a real number, got "
                            f"{type(entry).__name__} {entry!r}")
    try:
        return as_vector(value, name, size)
    except OverflowError:
        raise ValueError(f"{name}: an entry is too large for a "
                         f"float") from None


def as_positive_pair(value, name):
    """Return a positive scalar or pair as a 2-vector of floats > 0."""
    if np.ndim(value) == 0:
        return np.full(2, as_positive_scalar(value, name))
    vec = as_vector(value, name, 2)
    if np.any(vec <= 0):
        raise ValueError(f"{name}: entries must be > 0, got {vec.tolist()}")
    return vec


def as_positive_int(value, name, minimum=1):
    """Return `value` as an int >= `minimum` (default 1; bools refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name}: expected an integer, got "
                        f"{type(value).__name__}")
    if value < minimum:
        bound = "> 0" if minimum == 1 else f">= {minimum}"
        raise ValueError(f"{name}: must be {bound}, got {value}")
    return int(value)


def as_poles(poles, name, size):
    """Return `size` stable closed-loop poles as a complex array.

    The poles must be finite, have negative real parts and come in
    complex-conjugate pairs.
    """
    try:
        poles = np.atleast_1d(np.array(poles, dtype=complex))
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: expected numbers ({exc})") from None
    if poles.ndim != 1 or poles.size != size:
        raise ValueError(f"{name}: expected {size} poles, got shape "
                         f"{poles.shape}")
    if not np.all(np.isfinite(poles)):
        raise ValueError(f"{name}: has non-finite entries (NaN or inf)")
    if np.any(poles.real >= 0):
        raise ValueError(f"{name}: must have negative real parts, got "
                         f"{poles.tolist()}")
    if not np.allclose(np.sort_complex(poles), np.sort_complex(poles.conj())):
        raise ValueError(f"{name}: complex poles must come in conjugate pairs")
    return poles


def ndim_of(value):
    """`numpy.ndim`, or -1 for a value numpy cannot make an array of."""
    try:
        return np.ndim(value)
    except (TypeError, ValueError):
        return -1


def as_weight(value, name, size, default=None, definite=True):
    """Return a symmetric weight matrix of a quadratic cost.

    `None` gives `default` (the identity when that is None too); a
    positive scalar scales the identity; a matrix must be symmetric and
    positive definite (or semidefinite with ``definite=False``).
    """
    if value is None:
        return np.eye(size) if default is None else np.array(default, float)
    if ndim_of(value) == 0:
        return as_positive_scalar(value, name) * np.eye(size)
    mat = as_matrix(value, name, shape=(size, size))
    check_spd(mat, name, semidefinite=not definite)
    return mat


def check_hurwitz(A, name, rtol=1e-10):
    """Raise `ValueError` unless every eigenvalue of `A` has Re < 0.

    An eigenvalue within rounding of the imaginary axis (Re >= -rtol
    times the largest entry) counts as not stable: the Lyapunov equation
    is then numerically singular.
    """
    eigs = np.linalg.eigvals(A)
    margin = rtol * max(1.0, float(np.abs(A).max()) if A.size else 1.0)
    bad = eigs[eigs.real >= -margin]
    if bad.size:
        shown = ", ".join(f"{complex(e):.4g}" for e in bad)
        raise ValueError(f"{name}: not Hurwitz; eigenvalues with "
                         f"non-negative real part: {shown}")
    return eigs


def check_spd(M, name, rtol=1e-10, semidefinite=False):
    """Raise `ValueError` unless `M` is symmetric positive definite."""
    if M.shape[0] != M.shape[1]:
        raise ValueError(f"{name}: must be square, got "
                         f"{M.shape[0]}x{M.shape[1]}")
    scale = max(1.0, np.abs(M).max())
    if not np.allclose(M, M.T, rtol=0, atol=rtol * scale):
        raise ValueError(f"{name}: must be symmetric")
    eigs = np.linalg.eigvalsh((M + M.T) / 2)
    if semidefinite and eigs.min() < -rtol * scale:
        raise ValueError(f"{name}: must be positive semidefinite; smallest "
                         f"eigenvalue is {eigs.min():.4g}")
    if not semidefinite and eigs.min() <= 0:
        raise ValueError(f"{name}: must be positive definite; smallest "
                         f"eigenvalue is {eigs.min():.4g}")
    return eigs


def check_full_column_rank(B, name):
    """Raise `ValueError` unless `B` has full column rank."""
    if B.shape[1] == 0:
        raise ValueError(f"{name}: must have at least one column (input)")
    rank = np.linalg.matrix_rank(B)
    if rank < B.shape[1]:
        raise ValueError(f"{name}: must have full column rank "
                         f"({B.shape[1]}), got rank {rank}")
    # (B^T B)^-1 of the law: it must exist in floating point too (entries
    # of 1e-200 have full rank but B^T B underflows to 0)
    with np.errstate(all="ignore"):
        gram = B.T @ B
        cond = np.linalg.cond(gram) if np.all(np.isfinite(gram)) else np.inf
    if not cond < 1 / np.finfo(float).eps:
        raise ValueError(f"{name}: B^T B is numerically singular (condition "
                         f"number {cond:.3g}); rescale the inputs")
    return rank


def as_learning_rate(value, name, size):
    """Return a `size` x `size` SPD learning-rate matrix.

    `None` gives the identity (the paper's law); a positive scalar gives
    that multiple of the identity; a matrix must be symmetric positive
    definite.
    """
    if value is None:
        return np.eye(size)
    if ndim_of(value) == 0:
        return as_positive_scalar(value, name) * np.eye(size)
    mat = as_matrix(value, name, shape=(size, size))
    check_spd(mat, name)
    return mat


def lookup(registry, key, name, hint=""):
    """Return ``registry[key]``, or raise a `ValueError` listing the keys.

    Parameters
    ----------
    registry : dict
        Entries by name (controllers, scenarios, modifications ...).
    key : str
        The name asked for.
    name : str
        Name of the argument, which the message starts with.
    hint : str, optional
        Appended to the message, e.g. ``" or pass an IO system"``.
    """
    if key not in registry:
        raise ValueError(f"{name}: unknown name {key!r}; choose one of "
                         f"{sorted(registry)}{hint}")
    return registry[key]



def keywords_of(*functions, exclude=()):
    """Return the keyword names the functions accept (a sorted list)."""
    names = set()
    for function in functions:
        for par in inspect.signature(function).parameters.values():
            if par.kind in (par.POSITIONAL_OR_KEYWORD, par.KEYWORD_ONLY):
                names.add(par.name)
    return sorted(names - set(exclude))


def check_keywords(kwargs, allowed, owner):
    """Raise `TypeError` for a keyword of `kwargs` not in `allowed`.

    The message names the keyword, `owner` (the function it was passed
    to) and the close matches among `allowed`
    (`difflib.get_close_matches`), e.g. ``gama: unknown keyword of
    adaptive_law; did you mean gamma_x, gamma_r?``.
    """
    allowed = list(allowed)
    for key in kwargs:
        if key in allowed:
            continue
        close = difflib.get_close_matches(str(key), allowed, n=3, cutoff=0.6)
        hint = (f"did you mean {', '.join(close)}?" if close else
                f"known keywords are {', '.join(sorted(allowed))}")
        raise TypeError(f"{key}: unknown keyword of {owner}; {hint}")
    return kwargs


#: Keywords python-control's system factories (`control.nlsys`,
#: `control.ss`) take besides the model itself.
SYSTEM_KEYWORDS = ("name", "inputs", "outputs", "states", "params", "dt")


def check_system_keywords(kwargs, factory, refuse_dt=True):
    """Check the ``**kwargs`` a factory passes on to `control.nlsys`/`ss`.

    An unknown keyword raises `TypeError` naming it and its close matches
    among `SYSTEM_KEYWORDS` and the factory's own keywords; with
    `refuse_dt`, a non-zero ``dt`` raises `ValueError` (see
    `refuse_timebase`). The one-line call in a factory::

        check_system_keywords(kwargs, adaptive_law)
    """
    name = getattr(factory, "__name__", str(factory))
    allowed = sorted(set(SYSTEM_KEYWORDS) | set(keywords_of(factory)))
    check_keywords(kwargs, allowed, name)
    if refuse_dt:
        refuse_timebase(kwargs, name)
    return kwargs


def refuse_timebase(kwargs, owner):
    """Refuse a ``dt`` keyword that would make a continuous block discrete.

    python-control's ``dt`` on a block built from continuous-time
    equations silently changes its meaning (a difference equation with
    the same matrices); ``dt=0`` (continuous) is accepted.
    """
    dt = kwargs.get("dt", 0)
    if dt is None or (isinstance(dt, numbers.Real) and not isinstance(dt, bool)
                      and dt == 0):
        return kwargs
    raise ValueError(f"dt: {owner} is a continuous-time model; dt={dt!r} "
                     f"would reinterpret its equations as a difference "
                     f"equation. Leave dt out, discretize the result with "
                     f"control.sample_system, or run it under a sampled "
                     f"controller with mrac_control.sampled_system")


def as_solver_method(value, name="method"):
    """Return a `solve_ivp` method: one of its names or an OdeSolver class."""
    from scipy.integrate import OdeSolver

    if isinstance(value, str):
        if value not in SOLVE_IVP_METHODS:
            close = difflib.get_close_matches(value, SOLVE_IVP_METHODS, n=2)
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise ValueError(f"{name}: unknown solve_ivp method {value!r}; "
                             f"choose one of {list(SOLVE_IVP_METHODS)}{hint}")
        return value
    if isinstance(value, type) and issubclass(value, OdeSolver):
        return value
    raise TypeError(f"{name}: expected a solve_ivp method name or an "
                    f"OdeSolver subclass, got {type(value).__name__}")


def as_tolerance(value, name):
    """Return a solver tolerance: a finite float > 0 (below 1)."""
    value = as_positive_scalar(value, name)
    if value >= 1:
        raise ValueError(f"{name}: must be < 1 (a relative or absolute "
                         f"tolerance), got {value}")
    return value


def as_budget(value, name, default, integer=False):
    """Return a budget: ``'auto'`` gives `default`, None disables it.

    Otherwise a number > 0 (an integer when `integer`).
    """
    if isinstance(value, str):
        if value != "auto":
            raise ValueError(f"{name}: expected 'auto', None or a number "
                             f"> 0, got {value!r}")
        return default
    if value is None:
        return None
    if integer:
        return as_positive_int(value, name)
    return as_positive_scalar(value, name)
def as_sample_time(value, name, allow_continuous=True):
    """Return a sample time Ts > 0 as a float.

    With `allow_continuous`, None and 0 (python-control's continuous
    time) give None. ``True`` (python-control's "discrete, sample time
    unspecified") is refused: a discretisation needs a number.
    """
    if allow_continuous and (value is None or (
            not isinstance(value, bool) and isinstance(value, numbers.Real)
            and value == 0)):
        return None
    if value is True:
        raise ValueError(f"{name}: needs a sample time in seconds, got True")
    return as_positive_scalar(value, name)


def check_schur(A, name):
    """Raise `ValueError` unless every eigenvalue of `A` has |z| < 1."""
    eigs = np.linalg.eigvals(A)
    bad = eigs[np.abs(eigs) >= 1]
    if bad.size:
        shown = ", ".join(f"{complex(e):.4g}" for e in bad)
        raise ValueError(f"{name}: not Schur stable (discrete time); "
                         f"eigenvalues with |z| >= 1: {shown}")
    return eigs


def check_continuous(sys, name):
    """Raise `ValueError` unless `sys` is a continuous-time system."""
    if sys.dt is not None and sys.dt != 0 and sys.nstates:
        raise ValueError(f"{name}: must be a continuous-time system, got "
                         f"{sys.name!r} with dt={sys.dt}")


def check_discrete(sys, name, dt):
    """Raise `ValueError` unless `sys` runs at sample time `dt`.

    A system without states and python-control's ``dt=True`` or
    ``dt=None`` (any time base) are accepted.
    """
    if sys.dt is None or sys.dt is True or sys.dt == dt:
        return
    if sys.dt == 0 and not sys.nstates:
        return
    kind = "continuous-time" if sys.dt == 0 else f"sampled at dt={sys.dt}"
    raise ValueError(f"{name}: must be a discrete-time system with "
                     f"dt={dt}, got {sys.name!r}, {kind}")


