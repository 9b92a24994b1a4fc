"""One right-hand side for a whole interconnected loop, generated.

`LoopCode` reads an `control.InterconnectedSystem` -- its blocks, their
order and sizes, and the connection, input and output maps of
`control.interconnect` -- and writes the Python source of two functions
that evaluate the loop at once:

- ``rhs(t, z, uin, theta, dz, sig)``: the state derivative;
- ``out_fn(t, z, uin, theta, y, sig)``: the loop's outputs;

where z is the loop's state (in ``loop.state_labels`` order), uin its
inputs, theta the blocks' parameter vectors end to end and sig a scratch
buffer of all block signals. Each block is evaluated by the functions of
its `mrac_control.kernel.Kernel` (or, for a `control.StateSpace`, by
`linear_update`/`linear_output`), imported by name: the generated code
holds no equation of its own, only the wiring. Blocks are evaluated in
an order that respects direct feedthrough, the order python-control's
fixed-point iteration converges to.

The source is written to a cache directory and imported as a module, in
two variants: plain Python, and compiled by numba together with the
integrator of `mrac_control.engine.dopri` for one method (numba caches the
compiled code next to the file, so a loop of the same structure compiles
once per machine and method). A
module's name is the hash of its text, which holds the package's
version and the hash of every source it calls, so a changed equation
compiles anew; entries unused for `CACHE_MAX_AGE` days are evicted.
numba is imported when a compiled module is first loaded, and
`compiling` says on stderr when a call compiles (its first on a
machine), naming the loop.
"""

import contextlib
import functools
import hashlib
import importlib.util
import inspect
import marshal
import os
import pathlib
import re
import sys
import tempfile
import time

import control as ct
import numpy as np

from .._package import package_version
from ..kernel.jit import NUMBA, jitable, register_jitables
from .dopri import source as integrator_source
from ..kernel.kernel import (LINEAR_LAYOUT, kernel_of, linear_output,
                             linear_update, pack_linear)
from .specialise import structure_tables

__all__ = ["LoopCode", "cache_dir", "evict_old_entries", "compiling",
           "CACHE_MAX_AGE"]

#: Days after its last use that a generated module is evicted.
CACHE_MAX_AGE = 30.0


def cache_dir():
    """Return the folder of the generated modules.

    ``$MRAC_CONTROL_CACHE`` when set, else ``~/.cache/mrac_control``
    (a temporary folder when the home folder is not writable).
    """
    root = os.environ.get("MRAC_CONTROL_CACHE")
    path = (pathlib.Path(root) if root else
            pathlib.Path.home() / ".cache" / "mrac_control")
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".write-test"
        probe.touch()
        probe.unlink()
    except OSError:
        path = pathlib.Path(tempfile.gettempdir()) / "mrac_control_cache"
        path.mkdir(parents=True, exist_ok=True)
    return path


def _importable(func):
    """Return (module, name) if `func` is a module-level function."""
    module = sys.modules.get(getattr(func, "__module__", None))
    name = getattr(func, "__qualname__", "")
    if module is not None and "." not in name \
            and getattr(module, name, None) is func:
        return func.__module__, name
    return None


class _Block:
    """How one block of the loop is evaluated."""

    def __init__(self, sys_, prefix):
        self.sys = sys_
        self.kernel = kernel_of(sys_)
        self.sub = None
        if isinstance(sys_, ct.InterconnectedSystem):
            # a nested loop: its own generated functions, called as a block
            inner = LoopCode(sys_, prefix=prefix)
            if all(b.named for b in inner.blocks):
                self.sub = inner
        if self.sub is not None:
            self.update = self.output = None
            self.jit, self.named = self.sub.jit, True
            self.through = self.sub.through()
            self.feedthrough = tuple(sorted(self.through))
            return
        self.layout = None
        if isinstance(sys_, ct.StateSpace):
            self.update, self.output = linear_update, linear_output
            self.feedthrough = bool(np.any(sys_.D != 0))
            self.jit = True
            self.layout = LINEAR_LAYOUT
        elif self.kernel is not None:
            self.update, self.output = self.kernel.update, self.kernel.output
            self.feedthrough = self.kernel.feedthrough
            self.jit = self.kernel.jit
            self.layout = self.kernel.layout
        else:
            self.update = self.output = None
            self.feedthrough, self.jit = True, False
        ft = self.feedthrough
        self.through = (set(range(sys_.noutputs)) if ft is True else
                        set() if ft is False else set(ft))
        funcs = [f for f in (self.update, self.output) if f is not None]
        self.named = bool(funcs) and all(_importable(f) for f in funcs)
        if not self.named:
            self.jit = False

    def theta(self, params, horizon):
        """Return the block's parameter vector for merged `params`."""
        if self.sub is not None:
            return self.sub.theta(params, horizon)
        if isinstance(self.sys, ct.StateSpace):
            return pack_linear(self.sys)
        if self.kernel is not None:
            return np.asarray(self.kernel.pack(params, horizon), dtype=float)
        return np.zeros(0)


def _expr(row_y, row_u, ny):
    """Return the source of one block input from the maps' rows."""
    terms = []
    for kind, row in (("sig", row_y), ("uin", row_u)):
        for j in np.flatnonzero(row):
            gain = float(row[j])
            ref = f"{kind}[{j}]"
            terms.append(ref if gain == 1 else f"-{ref}" if gain == -1
                         else f"{gain!r} * {ref}")
    if not terms:
        return "0.0"
    return " + ".join(terms).replace("+ -", "- ")


class LoopCode:
    """The generated functions of one loop structure.

    Attributes
    ----------
    loop : control.InterconnectedSystem
    blocks : list of _Block
    jit : bool
        Whether every block can be compiled (numba installed, all
        blocks kernels or state-space systems).
    source : str
        The generated wiring code.
    key : str
        Hash of the source: loops with equal keys share the modules.
    """

    def __init__(self, loop, prefix=""):
        if not isinstance(loop, ct.InterconnectedSystem):
            raise TypeError(f"loop: expected a control.InterconnectedSystem, "
                            f"got {type(loop).__name__}")
        self.loop = loop
        self.prefix = prefix
        self.blocks = [_Block(s, f"{prefix}b{b}_")
                       for b, s in enumerate(loop.syslist)]
        self.jit = NUMBA and all(b.jit for b in self.blocks)
        self.state_labels = list(loop.state_labels)
        self.output_labels = list(loop.output_labels)
        self.input_labels = list(loop.input_labels)
        self._layout()
        self.source = self._source()
        self.key = hashlib.sha1(self.source.encode()).hexdigest()[:16]
        self._modules = {}

    def _layout(self):
        loop = self.loop
        self.ny = sum(s.noutputs for s in loop.syslist)
        self.nu = sum(s.ninputs for s in loop.syslist)
        offsets = {"x": [0], "u": [0], "y": [0]}
        for s in loop.syslist:
            offsets["x"].append(offsets["x"][-1] + s.nstates)
            offsets["u"].append(offsets["u"][-1] + s.ninputs)
            offsets["y"].append(offsets["y"][-1] + s.noutputs)
        self.offsets = offsets
        # the signal buffer: block outputs, block inputs, then the
        # buffers of the nested loops (no allocation per evaluation)
        self.scratch = {}
        self.nsig = self.ny + self.nu
        for b, block in enumerate(self.blocks):
            if block.sub is not None:
                self.scratch[b] = self.nsig
                self.nsig += block.sub.nsig
        self.order = self._order()

    def _order(self):
        """The output evaluations, in an order that respects feedthrough.

        A list of (block, stage): stage ``'early'`` evaluates a block's
        outputs before its inputs are known (right for the outputs that
        do not read them), ``'late'`` after. A block whose outputs all
        read the input has only a late stage, one whose outputs read
        none only an early one, others both.
        """
        C = np.asarray(self.loop.connect_map)
        uoff = self.offsets["u"]
        nb = len(self.blocks)
        owner = [(a, k) for a in range(nb)
                 for k in range(self.blocks[a].sys.noutputs)]
        needs = []
        for b in range(nb):
            rows = C[uoff[b]:uoff[b + 1]]
            sources = set()
            for j in np.flatnonzero(np.any(rows != 0, axis=0)):
                a, k = owner[j]
                stage = "late" if k in self.blocks[a].through else "early"
                sources.add((a, stage))
            needs.append(sources)
        steps = [(b, "early") for b in range(nb)
                 if len(self.blocks[b].through) < self.blocks[b].sys.noutputs]
        done = set(steps)
        pending = [b for b in range(nb) if self.blocks[b].through]
        while pending:
            ready = [b for b in pending
                     if all(src in done or (src[1] == "early"
                                            and (src[0], "late") in done)
                            for src in needs[b] if src != (b, "late"))
                     and (b, "late") not in needs[b]]
            if not ready:
                names = [self.blocks[b].sys.name for b in pending]
                raise ValueError(f"loop: algebraic loop through the blocks "
                                 f"{names} (direct feedthrough in a cycle)")
            for b in ready:
                steps.append((b, "late"))
                done.add((b, "late"))
            pending = [b for b in pending if b not in ready]
        return steps

    def through(self):
        """Return the loop outputs that read the loop's inputs directly.

        A block input reads them when the input map or a block output
        that reads them feeds it; a block output reads them when it is
        a feedthrough output of a block with such an input.
        """
        C = np.asarray(self.loop.connect_map)
        M = np.asarray(self.loop.input_map)
        uo, yo = self.offsets["u"], self.offsets["y"]
        # the signal buffer: block outputs, then block inputs
        reads = np.zeros(self.ny + self.nu, dtype=bool)
        changed = True
        while changed:
            changed = False
            for b, block in enumerate(self.blocks):
                rows = slice(uo[b], uo[b + 1])
                fed = (np.any(M[rows] != 0, axis=1)
                       | np.any(C[rows][:, reads[:self.ny]] != 0, axis=1))
                reads[self.ny + uo[b]:self.ny + uo[b + 1]] = fed
                for k in (block.through if np.any(fed) else ()):
                    if not reads[yo[b] + k]:
                        reads[yo[b] + k] = changed = True
        O = np.asarray(self.loop.output_map)
        return {k for k in range(O.shape[0]) if np.any(O[k][reads] != 0)}

    def _call(self, b, which, first_arg, header=None):
        xo, uo = self.offsets["x"], self.offsets["u"]
        x = _window_src("z", xo[b], xo[b + 1])
        u = _window_src("sig", self.ny + uo[b], self.ny + uo[b + 1])
        if header is None:
            th = (f"_window(theta, int(theta[{b}]), "
                  f"int(theta[{b + 1}]) - int(theta[{b}]))")
        else:
            th = _window_src("theta", header[b], header[b + 1])
        if b in self.scratch:
            start = self.scratch[b]
            first_arg += ", " + _window_src(
                "sig", start, start + self.blocks[b].sub.nsig)
        return f"{self.prefix}{which}{b}(t, {x}, {u}, {th}, {first_arg})"

    def _inputs_src(self, b):
        C = np.asarray(self.loop.connect_map)
        M = np.asarray(self.loop.input_map)
        uo = self.offsets["u"]
        return [f"    sig[{self.ny + k}] = {_expr(C[k], M[k], self.ny)}"
                for k in range(uo[b], uo[b + 1])]

    def _outputs_src(self):
        yo = self.offsets["y"]
        lines = []
        for b, stage in self.order:
            if stage == "late":
                lines += self._inputs_src(b)
            if self.blocks[b].sys.noutputs:
                lines.append("    " + self._call(
                    b, "out", _window_src("sig", yo[b], yo[b + 1])))
        return lines

    def structure(self, theta):
        """Return the structure of each block's part of `theta`.

        One entry per block: the tables of `structure_tables` (the
        sizes, codes and flags of its declared layout), the tuple of a
        nested loop's entries, or None for a block with no layout. Two
        parameter vectors of the same structure run the same
        specialised module.
        """
        theta = np.asarray(theta, dtype=float)
        entries = []
        for b, block in enumerate(self.blocks):
            part = theta[int(theta[b]):int(theta[b + 1])]
            if block.sub is not None:
                entries.append(block.sub.structure(part))
            elif block.layout is not None and part.size:
                tables = structure_tables(block.layout, part)
                entries.append(None if tables is None else tuple(
                    (name, tuple(sorted(values.items())))
                    for name, values in sorted(tables.items())))
            else:
                entries.append(None)
        return tuple(entries)

    def _specialises(self, structure):
        """True if a block of `structure` has a size, code or flag."""
        for block, entry in zip(self.blocks, structure):
            if block.sub is not None:
                if entry is not None and block.sub._specialises(entry):
                    return True
            elif entry is not None and any(values for _, values in entry):
                return True
        return False

    def _source(self, structure=None):
        p = self.prefix
        head = ["import math", "import numpy as np",
                "from mrac_control.kernel.views import borrowed as _borrowed",
                "from mrac_control.kernel.views import window as _window",
                ""]
        nested = []
        #: names of the functions this source defines (numba wraps them)
        self.defined = [f"{p}rhs", f"{p}out_fn"]
        for b, block in enumerate(self.blocks):
            tables = None if structure is None else structure[b]
            if block.sub is not None:
                inner = block.sub
                nested += [inner._source(tables), *_nested_calls(p, b, inner)]
                self.defined = inner.defined + [f"{p}upd{b}", f"{p}out{b}"] \
                    + self.defined
                continue
            for which, func in (("upd", block.update), ("out", block.output)):
                if func is None:
                    continue
                if block.named:
                    module, name = _importable(func)
                    alias = f"{p}{which}{b}"
                    if tables is None:
                        head.append(f"from {module} import {name} as {alias}")
                        continue
                    head += [f"from {module} import {name} as _{alias}",
                             f"{alias} = _specialise(_{alias}, "
                             f"{_tables_source(tables)})"]
        rhs = ["", "", f"def {p}rhs(t, z, uin, theta, dz, sig):"]
        rhs += _borrow_lines("z", "uin", "theta", "dz", "sig")
        rhs += self._outputs_src()
        xo = self.offsets["x"]
        for b, block in enumerate(self.blocks):
            if block.sys.nstates:
                if len(block.through) < block.sys.noutputs:
                    rhs += self._inputs_src(b)
                rhs.append("    " + self._call(
                    b, "upd", _window_src("dz", xo[b], xo[b + 1])))
        out = ["", "", f"def {p}out_fn(t, z, uin, theta, y, sig):"]
        out += _borrow_lines("z", "uin", "theta", "y", "sig")
        out += self._outputs_src()
        O = np.asarray(self.loop.output_map)
        for k in range(O.shape[0]):
            out.append(f"    y[{k}] = "
                       f"{_expr(O[k], np.zeros(0), self.ny)}")
        sizes = [f"{p}NZ = {self.loop.nstates}",
                 f"{p}NOUT = {self.loop.noutputs}",
                 f"{p}NSIG = {self.nsig}"]
        return "\n".join(head + nested + sizes + rhs + out) + "\n"

    # --- modules -------------------------------------------------------

    def module(self, jit, theta=None, method="RK45"):
        """Return the generated module, compiled (jit) or plain Python.

        A compiled module carries the integrator of `method` (a key of
        `mrac_control.engine.dopri.METHODS`), and only that one.

        With `theta` (one vector, or one per run: rows of the same
        structure) the compiled module is specialised on its structure
        (`structure`): the blocks' sizes, codes and flags are literals,
        so numba unrolls what they bound. Without it, for rows of
        different structures, or when no block declares a size, code or
        flag (nothing to specialise), it is the module that reads them
        from theta.
        """
        if jit and not self.jit:
            raise ValueError("jit: this loop has blocks numba cannot "
                             "compile; use engine='generated'")
        structure = None
        if jit and theta is not None:
            rows = np.atleast_2d(np.asarray(theta, dtype=float))
            first = self.structure(rows[0])
            header = rows[:, :len(self.blocks) + 1]
            if self._specialises(first) and np.all(
                    header == header[0]) and all(
                    self.structure(row) == first for row in rows[1:]):
                structure = first
        method = method if jit else None
        key = (jit, structure, method)
        if key not in self._modules:
            self._modules[key] = _load(self, jit, structure, method)
        return self._modules[key]

    def bind_params(self, module, params=None):
        """Give the blocks `module` runs in Python the call's `params`.

        Kernel blocks read theta; a block that is not a kernel is
        evaluated through its own python-control functions, with its
        parameters merged with the loop's and the call's as
        `control.input_output_response` merges them.
        """
        for b, block in enumerate(self.blocks):
            if not block.named:
                merged = dict(block.sys.params)
                merged.update(self.loop.params)
                merged.update(params or {})
                module._OPAQUE[b] = _Opaque(block.sys, merged)
        return module

    def theta(self, params=None, horizon=0.0):
        """Return the loop's parameter vector theta.

        It starts with the offsets of the blocks' parts (nb + 1 numbers,
        as floats), then each block's vector (`Kernel.pack`). `params`
        overrides the blocks' own and the loop's parameters as in
        `control.input_output_response`; `horizon` is the last time the
        run needs.
        """
        parts = []
        for block in self.blocks:
            merged = dict(block.sys.params)
            merged.update(self.loop.params)
            merged.update(params or {})
            parts.append(block.theta(merged, horizon))
        nb = len(parts)
        bounds = nb + 1 + np.concatenate([[0], np.cumsum([p.size
                                                          for p in parts])])
        return np.concatenate([bounds.astype(float), *parts])


def _window_src(name, start, stop):
    """The source of the view ``name[start:stop]`` with a literal length."""
    return f"_window({name}, {start}, {stop - start})"


def _borrow_lines(*names):
    """Rebind the arguments to views without reference counts (free views)."""
    return [f"    {name} = _borrowed({name})" for name in names]


def _nested_calls(p, b, inner):
    """Block functions of a nested loop: its rhs and outputs.

    Its signal buffer is a part of the outer loop's (`LoopCode.scratch`).
    """
    q = inner.prefix
    return [f"def {p}upd{b}(t, x, u, theta, dx, sig):",
            f"    {q}rhs(t, x, u, theta, dx, sig)",
            "",
            f"def {p}out{b}(t, x, u, theta, y, sig):",
            f"    {q}out_fn(t, x, u, theta, y, sig)",
            ""]


def _opaque_source(code):
    """Calls of blocks that are not named kernels, through python-control."""
    lines = ["", "", "_OPAQUE = {}", ""]
    for b, block in enumerate(code.blocks):
        if block.named:
            continue
        for which in ("upd", "out"):
            lines += [f"def {which}{b}(t, x, u, theta, target):",
                      f"    target[:] = _OPAQUE[{b}].{which}(t, x, u)"]
    return "\n".join(lines) + "\n"


class _Opaque:
    """A block evaluated by its own python-control functions."""

    def __init__(self, sys_, params):
        self.sys, self.params = sys_, params

    def upd(self, t, x, u):
        return self.sys.updfcn(t, np.array(x), np.array(u), self.params)

    def out(self, t, x, u):
        if self.sys.outfcn is None:
            return np.array(x)
        return self.sys.outfcn(t, np.array(x), np.array(u), self.params)


def _tables_source(entry):
    """The literal ``{layout: {slot: value}}`` of a block's structure."""
    return "{" + ", ".join(
        f"{name!r}: {{" + ", ".join(f"{slot}: {value}"
                                    for slot, value in values) + "}"
        for name, values in entry) + "}"


def _load(code, jit, structure=None, method="RK45"):
    """Write (if needed) and import the module of `code`.

    A compiled module ends with the integrator of `method`; the module's
    name is the hash of its text, so each method has its own.
    """
    source = code.source if structure is None else code._source(structure)
    if structure is not None:
        source = ("from mrac_control.engine.specialise import specialise "
                  "as _specialise\n" + source)
    parts = [source]
    if not all(b.named for b in code.blocks):
        parts.append(_opaque_source(code))
    if jit:
        register_jitables()     # the equations it calls, before it compiles
        _register_user_equations(code)
        parts = ["from numba import njit, prange"] + parts
        for name in code.defined:
            parts.append(f"{name} = njit(cache=True, nogil=True, "
                         f"error_model='numpy')({name})")
        parts.append(integrator_source(method))
    # numba's cache checks only this file: name the sources of the
    # functions it calls, so that a changed equation compiles anew.
    parts.insert(0, f"# mrac_control {package_version()}, equations: "
                    f"{_sources_digest(code)}")
    text = "\n".join(parts)
    digest = hashlib.sha1(text.encode()).hexdigest()[:16]
    name = f"mrac_loop_{digest}_{'jit' if jit else 'py'}"
    folder = cache_dir()
    _evict_once(folder)
    path = folder / f"{name}.py"
    if not path.exists():
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    else:
        _touch(path)
    if name in sys.modules and not hasattr(sys.modules[name], "_OPAQUE"):
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    # numba's cache finds the module of compiled code by name
    sys.modules[name] = module
    spec.loader.exec_module(module)
    if hasattr(module, "_OPAQUE"):
        code.bind_params(module)
    return module


def _compiles(func):
    """Whether calling numba's `func` compiles: not yet here nor on disk."""
    if getattr(func, "signatures", None) is None:     # not numba's
        return False
    if func.signatures:
        return False
    try:
        index = func._cache._cache_file._index_path
    except AttributeError:         # numba's internals moved: assume so
        return True
    return not os.path.exists(index)


@contextlib.contextmanager
def compiling(module, entry, loop, stream=None):
    """Say on stderr that a call of `entry` of `module` compiles, and how long.

    A compiled module's functions compile on their first call, once per
    machine: numba caches them on disk. When `entry` is neither compiled
    in this process nor in numba's cache, a line before the call names
    the loop and says so, and one after it gives the time taken;
    otherwise nothing is written.

    Parameters
    ----------
    module : module
        A module of `LoopCode.module`.
    entry : str
        The name of the function about to be called (``'rhs'``,
        ``'integrate_parallel'``, ...).
    loop : str
        The loop's name, for the message.
    stream : file, optional
        Where to write; default ``sys.stderr``.
    """
    func = getattr(module, entry, None)
    if func is None or not _compiles(func):
        yield
        return
    stream = sys.stderr if stream is None else stream
    print(f"mrac_control: compiling the loop {loop!r} ({entry}) with numba; "
          f"once per machine, then cached ...", file=stream, flush=True)
    start = time.perf_counter()
    from numba.core.errors import TypingError

    try:
        yield
    except TypingError as error:
        found = re.findall(r"Untyped global name '(\w+)'", str(error))
        what = (f"it calls {found[-1]!r}, which numba cannot type" if found
                else str(error).strip().splitlines()[0])
        raise TypeError(
            f"engine: the loop {loop!r} does not compile with numba "
            f"({what}): a block's kernel functions and every "
            f"function they call must be numba code; mark a helper with "
            f"mrac_control.kernel.jit.jitable, or run engine='generated'"
        ) from error
    print(f"mrac_control: compiled the loop {loop!r} ({entry}) in "
          f"{time.perf_counter() - start:.1f} s", file=stream, flush=True)


def _sources_digest(code):
    """Hash of the code of every function the module calls.

    The package's own files (where the equations and their helpers live)
    are hashed once per process; a user's kernel adds its module's file,
    or, for a function defined outside a file (a notebook cell,
    ``python -``), its source or else its compiled code. (A helper such
    a function calls, defined in another cell, is not part of the key:
    restart the kernel after changing one.)
    """
    package = pathlib.Path(__file__).resolve().parents[1]
    own = {}
    for block in _all_blocks(code):
        for func in (block.update, block.output):
            if func is not None and block.named:
                path = getattr(sys.modules.get(func.__module__), "__file__",
                               None)
                if path is None or package not in \
                        pathlib.Path(path).resolve().parents:
                    own[f"{func.__module__}.{func.__qualname__}"] = func
    digest = hashlib.sha1(_package_digest().encode())
    for name in sorted(own):
        digest.update(name.encode())
        digest.update(_function_code(own[name]))
    return digest.hexdigest()[:16]


def _function_code(func):
    """The bytes that identify a function: its file, source or bytecode."""
    path = getattr(sys.modules.get(func.__module__), "__file__", None)
    if path is not None and os.path.isfile(path):
        return pathlib.Path(path).read_bytes()
    try:
        return inspect.getsource(func).encode()
    except (OSError, TypeError):
        return marshal.dumps(func.__code__)


def _register_user_equations(code):
    """Let compiled code call a user's kernel functions not marked `jitable`.

    A kernel written in a notebook cell or a script is compiled like the
    package's own (`mrac_control.kernel.jit.jitable` registers it with
    numba); a helper it calls must still be marked `jitable` itself.
    """
    for block in _all_blocks(code):
        if block.named and block.jit:
            for func in (block.update, block.output):
                if func is not None and not hasattr(func, "_jit_inline"):
                    jitable(func)


def _all_blocks(code):
    for block in code.blocks:
        yield block
        if block.sub is not None:
            yield from _all_blocks(block.sub)


@functools.lru_cache(maxsize=1)
def _package_digest():
    """Hash of the package's source files (the integrator is one)."""
    package = pathlib.Path(__file__).resolve().parents[1]
    digest = hashlib.sha1()
    for path in sorted(package.rglob("*.py")):
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _touch(path):
    try:
        os.utime(path)          # its last use, for the eviction
    except OSError:
        pass


def evict_old_entries(folder=None, max_age=CACHE_MAX_AGE, now=None):
    """Remove generated modules unused for `max_age` days.

    A module and numba's cache files of it (in ``__pycache__``) go
    together; a module's modification time is its last use.

    Parameters
    ----------
    folder : path-like, optional
        The cache folder; default `cache_dir`.
    max_age : float, optional
        Days; default `CACHE_MAX_AGE`.
    now : float, optional
        The time to measure from (seconds since the epoch); default now.

    Returns
    -------
    list of str
        The names of the modules removed.
    """
    folder = pathlib.Path(cache_dir() if folder is None else folder)
    limit = (time.time() if now is None else now) - 86400.0 * max_age
    removed = []
    for path in folder.glob("mrac_loop_*.py"):
        try:
            if path.stat().st_mtime >= limit:
                continue
            path.unlink()
        except OSError:
            continue
        removed.append(path.stem)
        for compiled in (folder / "__pycache__").glob(f"{path.stem}.*"):
            try:
                compiled.unlink()
            except OSError:
                pass
    return sorted(removed)


_EVICTED = set()


def _evict_once(folder):
    """Evict old entries the first time a process writes to `folder`."""
    if folder not in _EVICTED:
        _EVICTED.add(folder)
        evict_old_entries(folder)
