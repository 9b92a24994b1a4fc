"""Blocks whose equations are plain functions on numbers.

A python-control block is a pair of Python functions ``f(t, x, u,
params)`` and ``g(t, x, u, params)``. Here each block's arithmetic is
written once, as a `Kernel`: an update and an output function that take
the state, the input and a flat float vector of parameters, and write
their result into an array given by the caller,

.. math::

    \\text{update}(t, x, u, \\theta, \\dot x), \\qquad
    \\text{output}(t, x, u, \\theta, y), \\qquad
    \\theta = \\text{pack}(\\text{params}),

so that numba can compile them (see `mrac_control.kernel.jit`). `kernel_system`
wraps a kernel into a plain `control.NonlinearIOSystem` whose
``params`` are python-control parameters (``input_output_response(...,
params=...)`` varies them); the generated engines (`mrac_control.engine`)
recover the kernel from the block (`kernel_of`) and call the very same
functions, compiled, inside one generated right-hand side.

`control.StateSpace` blocks need no kernel: their equation is their
matrices, evaluated by `linear_update` and `linear_output`.
"""

from dataclasses import dataclass
from typing import Callable, Optional

import control as ct

import numpy as np

from .._validation import as_vector, check_system_keywords
from .jit import jitable
from .layout import Layout, array, matrix, size

__all__ = ["Kernel", "kernel_system", "kernel_of", "with_param_prefix",
           "pack_linear", "linear_update", "linear_output", "LINEAR_LAYOUT"]


@dataclass(frozen=True)
class Kernel:
    """The equations of one block, as plain functions on numbers.

    Parameters
    ----------
    update : callable or None
        ``update(t, x, u, theta, dx)`` writes the state derivative into
        `dx`; None for a static block.
    output : callable
        ``output(t, x, u, theta, y)`` writes the outputs into `y`.
    pack : callable
        ``pack(params, horizon)`` returns the parameter vector theta (a
        1D float array) from the block's python-control ``params`` (a
        dict) and the last time the run needs (blocks with time tables,
        such as seeded noise, size them from it; others ignore it):
        ``LAYOUT.packing(values)`` of the kernel's declared
        `mrac_control.kernel.Layout`.
    feedthrough : bool or tuple of int
        True if `output` reads the input u, False if only the state; or
        the indices of the outputs that read u (the others do not).
    jit : bool
        False if the functions cannot be compiled (e.g. they call a
        user's Python callable); the fast paths then run them in Python.
    """

    update: Optional[Callable]
    output: Callable
    pack: Callable
    feedthrough: object = True
    jit: bool = True

    @property
    def layout(self):
        """The declared `Layout` of theta, or None for a hand-packed one."""
        return getattr(self.pack, "layout", None)


#: Horizon (s) a block's parameter vector covers at first; doubled on
#: demand when a simulation runs longer. Short, so that a time table
#: (seeded noise) is sized from the run, not from a fixed guess.
_FIRST_HORIZON = 1.0


def _same_values(cached, params):
    """True if `params` binds the same keys to the same objects."""
    if cached is None or params is None or len(cached) != len(params):
        return False
    return all(key in params and params[key] is value
               for key, value in cached.items())


class _KernelFunction:
    """A block's ``updfcn`` or ``outfcn``: the kernel with its params.

    The parameter vector is packed once per set of parameter values and
    horizon. python-control rebuilds a block's params dict whenever the
    loop's ``output`` or ``dynamics`` is called (a guard's event function
    does so at every step), but as a shallow copy holding the same value
    objects, so a dict with the same keys bound to the same objects reuses
    the packed vector.
    """

    def __init__(self, kernel, which, size, gain_flags=(), initial_state=None,
                 info=None):
        self.kernel = kernel
        self.which = which
        self.size = size
        self.info = dict(info or {})
        self.gain_flags = tuple(gain_flags)
        self.initial_state = (None if initial_state is None else tuple(
            as_vector(np.ravel(initial_state), "initial_state", size)))
        self._func = kernel.update if which == "update" else kernel.output
        self._cache = (None, None, -np.inf)

    def theta(self, params, t=0.0):
        """Return the packed parameters for `params` at time `t`."""
        cached, theta, horizon = self._cache
        if not _same_values(cached, params) or t > horizon:
            horizon = max(_FIRST_HORIZON, 2.0 * float(t))
            theta = np.ascontiguousarray(self.kernel.pack(params, horizon),
                                         dtype=float)
            self._cache = (dict(params), theta, horizon)
        return theta

    def __call__(self, t, x, u, params):
        out = np.zeros(self.size)
        self._func(t, np.asarray(x, dtype=float), np.asarray(u, dtype=float),
                   self.theta(params, t), out)
        return out


def _gain_flags(gains, states):
    """One flag per state: True for the adaptive gains."""
    if gains is None or gains is False:
        return (False,) * len(states)
    if gains is True:
        return (True,) * len(states)
    gains = [gains] if isinstance(gains, str) else list(gains)
    unknown = [g for g in gains if g not in states]
    if unknown:
        raise ValueError(f"gains: {unknown} are not states of the block "
                         f"(states are {states})")
    return tuple(label in gains for label in states)


def _check_feedthrough(kernel, params, nstates, ninputs, noutputs, name):
    """Refuse a kernel whose undeclared outputs change with the input.

    The generated engines evaluate an output declared not to read u
    before u is known, so a wrong declaration would silently give a
    different answer there than python-control gives. The probe
    evaluates the outputs at a generic state for two generic inputs; a
    kernel that cannot be evaluated with its defaults is not probed.
    """
    ft = kernel.feedthrough
    quiet = [k for k in range(noutputs)
             if ft is False or (ft is not True and k not in set(ft))]
    if not quiet or not ninputs:
        return
    x = 0.3 + 0.1 * np.arange(nstates)
    y0, y1 = np.zeros(noutputs), np.zeros(noutputs)
    try:
        with np.errstate(all="ignore"):
            theta = kernel.pack(params, _FIRST_HORIZON)
            kernel.output(0.5, x, np.zeros(ninputs), theta, y0)
            kernel.output(0.5, x, 0.7 + 0.2 * np.arange(ninputs), theta, y1)
    except Exception:           # noqa: BLE001 - defaults a run completes
        return
    moved = [k for k in quiet if np.isfinite(y0[k]) and np.isfinite(y1[k])
             and y0[k] != y1[k]]
    if moved:
        raise ValueError(f"feedthrough: the kernel of block {name!r} "
                         f"declares outputs {moved} independent of the "
                         f"input, but they change with it; declare "
                         f"feedthrough=True or the indices that read it")


def kernel_system(kernel, defaults=None, *, inputs, outputs, states=None,
                  name=None, params=None, gains=None, initial_state=None,
                  info=None, **kwargs):
    """Create a `control.NonlinearIOSystem` from a `Kernel`.

    Parameters
    ----------
    kernel : Kernel
        The block's equations.
    defaults : dict, optional
        The block's python-control parameters as its factory computed
        them; the kernel packs them on every simulation, merged with the
        loop's and the caller's as python-control does.
    inputs, outputs : list of str
        Signal names (their number sets the sizes).
    states : list of str, optional
        State names; required when `kernel` has an update function.
    name : str, optional
        Block name.
    params : dict, optional
        Parameters a factory's caller passed (the standard ``params``
        keyword); they replace entries of `defaults`.
    gains : bool or list of str, optional
        The states that are adaptive gains (estimates a law adapts), as
        `mrac_control.gain_layout` reports them and ``gain_bound``
        guards them: True for every state, a list of state names, or
        None (default) for none.
    initial_state : array_like, optional
        Where the block's states start (one entry per state, e.g. a
        law's initial gains), as `mrac_control.initial_state` reads it
        and `mrac_control.simulate` starts the block. Default None:
        at zero.
    info : dict, optional
        Facts about the block that are not parameters of its equations
        (e.g. a law's concurrent-learning settings), by name, as
        `mrac_control.block_info` reads them: declared here, they survive
        copies of the block. Default None: none.
    **kwargs
        Passed on to `control.nlsys`.

    Returns
    -------
    control.NonlinearIOSystem
        A plain system; `kernel_of` returns its kernel.
    """
    if not isinstance(kernel, Kernel):
        raise TypeError(f"kernel: expected a Kernel, got "
                        f"{type(kernel).__name__}")
    check_system_keywords(kwargs, kernel_system, refuse_dt=False)
    states = [] if states is None else list(states)
    if (kernel.update is None) != (not states):
        raise ValueError("states: a kernel with an update function needs "
                         "state names, a static one none")
    if initial_state is not None and not states:
        raise ValueError("initial_state: a static block has no states")
    flags = _gain_flags(gains, states)
    _check_feedthrough(kernel, {**(defaults or {}), **(params or {})},
                       len(states), len(inputs), len(outputs), name)
    updfcn = (None if kernel.update is None
              else _KernelFunction(kernel, "update", len(states), flags,
                                   initial_state))
    if info is not None and not isinstance(info, dict):
        raise TypeError(f"info: expected a dict, got {type(info).__name__}")
    outfcn = _KernelFunction(kernel, "output", len(outputs), info=info)
    if states:
        kwargs["states"] = states
    return ct.nlsys(updfcn, outfcn, inputs=list(inputs),
                    outputs=list(outputs), name=name,
                    params={**(defaults or {}), **(params or {})}, **kwargs)


def kernel_of(sys):
    """Return the `Kernel` of a block made by `kernel_system`, or None.

    Parameters
    ----------
    sys : control.InputOutputSystem
        Any block.

    Returns
    -------
    Kernel or None
        The block's equations; None for a block not made by
        `kernel_system`.
    """
    outfcn = getattr(sys, "outfcn", None)
    if isinstance(outfcn, _KernelFunction):
        return outfcn.kernel
    return None


class _PrefixedPack:
    """A kernel's pack reading its own keys under a prefix."""

    def __init__(self, pack, prefix):
        self.pack, self.prefix = pack, prefix
        self.layout = getattr(pack, "layout", None)

    def __call__(self, params, horizon):
        n = len(self.prefix)
        own = {key[n:]: value for key, value in params.items()
               if key.startswith(self.prefix)}
        return self.pack({**params, **own}, horizon)


def with_param_prefix(sys, prefix):
    """Return a copy of a kernel block whose parameters carry a prefix.

    python-control's parameters are global by name: `control.interconnect`
    passes every block the union of the blocks' ``params``, so two blocks
    with a parameter of the same name (two adaptive laws, each with
    ``law_gain``) would both see one value. The copy stores each
    parameter ``k`` as ``prefix + k`` and reads it back from there.

    Parameters
    ----------
    sys : control.NonlinearIOSystem
        A block made by `kernel_system`.
    prefix : str
        Non-empty, e.g. ``'inner_'``.

    Returns
    -------
    control.NonlinearIOSystem
        The same block (signals, name, declared gains, initial state
        and info) with ``params`` renamed.
    """
    kernel = kernel_of(sys)
    if kernel is None:
        raise TypeError(f"sys: expected a block made by kernel_system, got "
                        f"{type(sys).__name__} {getattr(sys, 'name', '')!r}")
    if not isinstance(prefix, str) or not prefix:
        raise ValueError(f"prefix: expected a non-empty str, got {prefix!r}")
    renamed = Kernel(kernel.update, kernel.output,
                     _PrefixedPack(kernel.pack, prefix), kernel.feedthrough,
                     kernel.jit)
    copy = kernel_system(renamed, {prefix + k: v for k, v in sys.params.items()},
                         inputs=list(sys.input_labels),
                         outputs=list(sys.output_labels),
                         states=list(sys.state_labels) or None,
                         name=sys.name,
                         gains=[label for label, flag in zip(
                             sys.state_labels, sys.updfcn.gain_flags) if flag]
                         if sys.nstates else None,
                         initial_state=sys.updfcn.initial_state
                         if sys.nstates else None,
                         info=dict(sys.outfcn.info))
    return copy


#: The parameter vector of a `control.StateSpace` block: its sizes and
#: matrices, read by `linear_update` and `linear_output`.
LINEAR_LAYOUT = Layout("linear", size("n"), size("m"), size("p"),
                       array("A", "n", "n"), array("B", "n", "m"),
                       array("C", "p", "n"), array("D", "p", "m"))
_L = LINEAR_LAYOUT.slots
_static = LINEAR_LAYOUT.static


def pack_linear(sys):
    """Return the parameter vector of a `control.StateSpace` block.

    Parameters
    ----------
    sys : control.StateSpace
        A linear block.

    Returns
    -------
    ndarray
        The block's `LINEAR_LAYOUT` vector, 1D float.
    """
    return LINEAR_LAYOUT.pack(n=sys.nstates, m=sys.ninputs, p=sys.noutputs,
                              A=sys.A, B=sys.B, C=sys.C, D=sys.D)


@jitable
def linear_update(t, x, u, theta, dx):
    """Write dx = A x + B u (`LINEAR_LAYOUT`).

    Parameters
    ----------
    t : float
        Time (unused).
    x, u : ndarray
        State and input.
    theta : ndarray
        Parameter vector from `pack_linear`.
    dx : ndarray
        Written: the state derivative.
    """
    n, m = _static(theta, _L.n), _static(theta, _L.m)
    A, B = matrix(theta, _L.A, n, n), matrix(theta, _L.B, n, m)
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += A[i, j] * x[j]
        for j in range(m):
            acc += B[i, j] * u[j]
        dx[i] = acc


@jitable
def linear_output(t, x, u, theta, y):
    """Write y = C x + D u (`LINEAR_LAYOUT`).

    Parameters
    ----------
    t : float
        Time (unused).
    x, u : ndarray
        State and input.
    theta : ndarray
        Parameter vector from `pack_linear`.
    y : ndarray
        Written: the outputs.
    """
    n, m = _static(theta, _L.n), _static(theta, _L.m)
    p = _static(theta, _L.p)
    C, D = matrix(theta, _L.C, p, n), matrix(theta, _L.D, p, m)
    for i in range(p):
        acc = 0.0
        for j in range(n):
            acc += C[i, j] * x[j]
        for j in range(m):
            # a zero entry does not read u: the generated loops evaluate
            # a block without feedthrough before its inputs are set
            if D[i, j] != 0.0:
                acc += D[i, j] * u[j]
        y[i] = acc
