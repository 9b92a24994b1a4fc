"""Optional numba compilation of the package's equations.

Every equation of a block is a plain Python function on numbers and
arrays, decorated with `jitable`: with numba installed it is also
registered with numba (`numba.extending.register_jitable`), so that
compiled code can call it, while Python callers keep calling the plain
function. Without numba the decorator does nothing and the fast paths
fall back to Python.

numba is not imported with the package (it takes a second or more): the
decorated functions are recorded, and registered together by
`register_jitables` -- which the engine calls before it compiles a loop,
and `njit` before it compiles a function -- and every function decorated
after that is registered at once. Your own ``numba.njit`` code that
calls the package's equations compiles with `njit` of this module, or
after a call of `register_jitables`.
"""

import importlib
import importlib.util
import threading

__all__ = ["jitable", "compiled_as", "njit", "numba_available",
           "register_jitables", "NUMBA"]

#: True when numba is installed (found on the path; imported on first use).
NUMBA = importlib.util.find_spec("numba") is not None

#: (function, inline) decorated before numba was imported.
_PENDING = []
#: (function, factory) of `compiled_as` waiting for numba.
_PENDING_OVERLOADS = []
#: Set once numba is imported and `_PENDING` registered.
_READY = threading.Event()
_LOCK = threading.RLock()


def numba_available():
    """Return True if numba is installed, so the fast paths compile.

    numba itself is imported only when something compiles.

    Returns
    -------
    bool
        Whether numba is found on the path.
    """
    return NUMBA


def _register(func, inline):
    from numba.extending import register_jitable

    # forceinline: LLVM inlines the equation into its caller, so that a
    # loop's right-hand side is one function (numba's own IR inliner,
    # inline="always", is for the small helpers: on whole equations it
    # multiplies the compile time).
    register_jitable(inline="always" if inline else "never",
                     forceinline=True)(func)


def register_jitables():
    """Import numba and register every `jitable` function decorated so far.

    Called before the engine compiles a loop and by `njit`. Calling it
    again registers only what was decorated since.

    Raises
    ------
    ImportError
        If numba is not installed.
    """
    importlib.import_module("numba.extending")   # outside the lock

    with _LOCK:
        pending, _PENDING[:] = list(_PENDING), []
        overloads, _PENDING_OVERLOADS[:] = list(_PENDING_OVERLOADS), []
        _READY.set()
        for func, inline in pending:
            _register(func, inline)
        for func, factory in overloads:
            _overload(func, factory)


def jitable(func=None, *, inline=False):
    """Mark `func` as an equation that compiled code may call.

    The function is returned unchanged: Python calls it as it is, and
    numba (when installed) compiles it where compiled code calls it;
    ``inline=True`` asks numba to inline it into its callers in its own
    IR (small helpers on the hot path); every function is inlined by
    LLVM in any case. The registration waits until numba is imported
    (see `register_jitables`).
    """
    if func is None:
        return lambda f: jitable(f, inline=inline)
    func._jit_inline = inline
    if NUMBA:
        with _LOCK:
            if _READY.is_set():
                _register(func, inline)
            else:
                _PENDING.append((func, inline))
    return func


def _overload(func, factory):
    from numba.extending import overload

    overload(func, inline="always")(factory())


def compiled_as(func):
    """Give `func` another body in compiled code, from a factory.

    ``@compiled_as(func)`` decorates a factory called once numba is
    imported; it returns numba's typing function for `func` (see
    ``numba.extending.overload``), typically a lambda returning an
    implementation built on a numba intrinsic. Python callers keep
    calling `func` itself. For what Python cannot say: an array view
    without its reference count, a matrix view without a reshape call.

    Parameters
    ----------
    func : function
        The Python function.

    Returns
    -------
    callable
        A decorator of the factory (which it returns unchanged).
    """
    def decorate(factory):
        if NUMBA:
            with _LOCK:
                if _READY.is_set():
                    _overload(func, factory)
                else:
                    _PENDING_OVERLOADS.append((func, factory))
        return factory
    return decorate


def njit(*args, **kwargs):
    """`numba.njit` when numba is installed, else a no-op decorator."""
    if NUMBA:
        register_jitables()
        import numba

        return numba.njit(*args, **kwargs)
    if len(args) == 1 and callable(args[0]) and not kwargs:
        return args[0]
    return lambda func: func
