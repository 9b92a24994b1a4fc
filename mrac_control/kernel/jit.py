"""Optional numba compilation of the package's equations.

Every equation of a block is a plain Python function on numbers and
arrays, decorated with `jitable`: with numba installed it is also
registered with numba (`numba.extending.register_jitable`), so that
compiled code can call it, while Python callers keep calling the plain
function. Without numba the decorator does nothing and the fast paths
fall back to Python.

numba is not imported with the package (it takes a second or more): the
decorated functions are recorded, and registered together as soon as
numba is imported -- by the engine when it compiles a loop, by `njit`,
or by a user's own ``import numba`` (a one-shot import hook watches for
it) -- and every function decorated after that is registered at once.
Compiled code therefore finds every equation, whoever imports numba.
"""

import importlib
import importlib.abc
import importlib.util
import sys
import threading
import warnings

__all__ = ["jitable", "njit", "numba_available", "register_jitables",
           "NUMBA"]

#: True when numba is installed (found on the path; imported on first use).
NUMBA = importlib.util.find_spec("numba") is not None

#: (function, inline) decorated before numba was imported.
_PENDING = []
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

    register_jitable(inline="always" if inline else "never")(func)


def register_jitables():
    """Import numba and register every `jitable` function decorated so far.

    Called before the engine compiles a loop and by `njit`; ``import
    numba`` anywhere calls it too. Calling it again registers only what
    was decorated since.

    Raises
    ------
    ImportError
        If numba is not installed.
    """
    importlib.import_module("numba.extending")   # outside the lock

    with _LOCK:
        pending, _PENDING[:] = list(_PENDING), []
        _READY.set()
        for func, inline in pending:
            _register(func, inline)


def jitable(func=None, *, inline=False):
    """Mark `func` as an equation that compiled code may call.

    The function is returned unchanged: Python calls it as it is, and
    numba (when installed) compiles it where compiled code calls it;
    ``inline=True`` asks numba to inline it into its callers (small
    helpers on the hot path; inlining whole block equations made numba's
    inliner warn about its own IR, so they stay calls). The registration
    waits until numba is imported (see `register_jitables`).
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


def njit(*args, **kwargs):
    """`numba.njit` when numba is installed, else a no-op decorator."""
    if NUMBA:
        register_jitables()
        import numba

        return numba.njit(*args, **kwargs)
    if len(args) == 1 and callable(args[0]) and not kwargs:
        return args[0]
    return lambda func: func


class _AfterNumba(importlib.abc.MetaPathFinder):
    """Register the pending equations right after ``import numba`` runs.

    Finds numba's own spec (once, then leaves `sys.meta_path`) and wraps
    its loader, so that numba's ``__init__`` runs unchanged and
    `register_jitables` follows it.
    """

    def find_spec(self, name, path=None, target=None):
        if name != "numba":
            return None
        try:
            sys.meta_path.remove(self)
        except ValueError:
            pass
        spec = importlib.util.find_spec(name)
        if spec is None or spec.loader is None:
            return spec
        spec.loader = _ThenRegister(spec.loader)
        return spec


class _ThenRegister(importlib.abc.Loader):
    """numba's loader, followed by `register_jitables`."""

    def __init__(self, loader):
        self.loader = loader

    def create_module(self, spec):
        return self.loader.create_module(spec)

    def exec_module(self, module):
        module.__loader__ = module.__spec__.loader = self.loader
        self.loader.exec_module(module)
        try:
            register_jitables()
        except Exception as exc:   # a broken numba: the compile will say
            warnings.warn(f"mrac_control could not register its equations "
                          f"with numba: {exc}", RuntimeWarning, stacklevel=2)


if NUMBA:
    if "numba" in sys.modules:
        register_jitables()
    else:
        sys.meta_path.insert(0, _AfterNumba())
