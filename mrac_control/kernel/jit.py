"""Optional numba compilation of the package's equations.

Every equation of a block is a plain Python function on numbers and
arrays, decorated with `jitable`: with numba installed it is also
registered with numba (`numba.extending.register_jitable`), so that
compiled code can call it, while Python callers keep calling the plain
function. Without numba the decorator does nothing and the fast paths
fall back to Python.
"""

__all__ = ["jitable", "njit", "numba_available", "NUMBA"]

try:
    import numba as _numba
    from numba.extending import register_jitable as _register_jitable
except ImportError:  # pragma: no cover - exercised on machines without numba
    _numba = None

#: True when numba is installed.
NUMBA = _numba is not None


def numba_available():
    """Return True if numba is installed, so the fast paths compile.

    Returns
    -------
    bool
        Whether ``import numba`` succeeded.
    """
    return NUMBA


def jitable(func=None, *, inline=False):
    """Mark `func` as an equation that compiled code may call.

    The function is returned unchanged: Python calls it as it is, and
    numba (when installed) compiles it where compiled code calls it;
    ``inline=True`` asks numba to inline it into its callers (small
    helpers on the hot path; inlining whole block equations made numba's
    inliner warn about its own IR, so they stay calls).
    """
    if func is None:
        return lambda f: jitable(f, inline=inline)
    func._jit_inline = inline
    if NUMBA:
        _register_jitable(inline="always" if inline else "never")(func)
    return func


def njit(*args, **kwargs):
    """`numba.njit` when numba is installed, else a no-op decorator."""
    if NUMBA:
        return _numba.njit(*args, **kwargs)
    if len(args) == 1 and callable(args[0]) and not kwargs:
        return args[0]
    return lambda func: func
