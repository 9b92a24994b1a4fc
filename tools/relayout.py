"""Move the modules of mrac_control into folders by layer.

Run from anywhere inside the repository::

    python tools/relayout.py            # move, then rewrite references
    python tools/relayout.py --check    # say what would change, change nothing

The script is idempotent and may be rerun on a tree that is partly moved
(for instance after merging a branch that edited or added files at their
old paths):

1. **Moves.** Each module of `MOVES` that still exists at its old path is
   moved with ``git mv`` (so that git pairs the old and the new file); the
   packages of `PACKAGES` get their ``__init__.py`` when it is missing.
   Nothing else in a moved file changes in this phase.
2. **References.** Every reference to an old module is rewritten to the
   new one, in the whole repository:

   - imports in Python files, found with `ast`: relative imports inside
     the package are resolved to the absolute module (from the file's new
     location, or its old one for an import written before the move),
     mapped, and written relative to the file's new location; absolute
     imports (``from mrac_control.x import``, ``import mrac_control.x as
     y``, ``from mrac_control import x``) are mapped; only the module
     part of a statement changes;
   - ``__module__ = "mrac_control.old"`` of a class: ``"mrac_control"``
     when the class is re-exported there, else the new module;
   - a string naming a sibling file of a moved module (``"_dopri.py"``
     read by `pathlib.Path(__file__).with_name`) follows that sibling;
   - dotted module paths and file paths (``mrac_control.old.name``,
     ``mrac_control/old.py``) in every text file (py, md, rst, ipynb,
     toml, cfg, txt, json, ...), longest first, at word boundaries; a
     path that is still valid after the move (``mrac_control.kernel``
     becomes a package; ``mrac_control.adaptive_law`` is also the public
     function) is left alone in text and listed;
   - paths relative to the package (``"law_kernel.py"``) in the files of
     `PACKAGE_RELATIVE_PATHS` (the mutation table).

Add an entry to `MOVES` (old dotted module -> new dotted module) and rerun
to move one more module.

After a merge with edits made at the old paths: git's rename detection
carries the edits to the moved files; for a conflict in a file the script
moved or rewrote (typically an import block), take the other side's
version (``git checkout --theirs FILE && git add FILE``) and rerun: the
imports written for the old place are resolved from there. The script
refuses to run while files are unmerged.
"""

import argparse
import ast
import pathlib
import re
import subprocess
import sys

PACKAGE = "mrac_control"

#: Old dotted module -> new dotted module (lowest layer first).
MOVES = {
    # kernel/: block equations as plain numba-compilable functions
    "mrac_control.kernel": "mrac_control.kernel.kernel",
    "mrac_control.law_kernel": "mrac_control.kernel.law_equations",
    "mrac_control._jit": "mrac_control.kernel.jit",
    # blocks/: the generic MRAC blocks
    "mrac_control.refmodel": "mrac_control.blocks.refmodel",
    "mrac_control.modifications": "mrac_control.blocks.modifications",
    "mrac_control.features": "mrac_control.blocks.features",
    "mrac_control.shl": "mrac_control.blocks.shl",
    "mrac_control.concurrent": "mrac_control.blocks.concurrent",
    "mrac_control.indirect": "mrac_control.blocks.indirect",
    "mrac_control.mit_rule": "mrac_control.blocks.mit_rule",
    "mrac_control.l1": "mrac_control.blocks.l1",
    "mrac_control.gains": "mrac_control.blocks.gains",
    "mrac_control.adaptive_law": "mrac_control.blocks.law",
    "mrac_control.discrete": "mrac_control.blocks.discrete",
    # design/: design tools of the blocks
    "mrac_control.matching": "mrac_control.design.matching",
    "mrac_control.lyapunov": "mrac_control.design.lyapunov",
    "mrac_control.refmodel_analysis": "mrac_control.design.report",
    "mrac_control._design": "mrac_control.design.lqr",
    # sim/: simulation service, guards, sampled loops, diagrams
    "mrac_control.divergence": "mrac_control.sim.guards",
    "mrac_control._guard": "mrac_control.sim._watch",
    "mrac_control.sampled": "mrac_control.sim.sampled",
    "mrac_control._sampling": "mrac_control.sim._sampling",
    "mrac_control.history": "mrac_control.sim.history",
    "mrac_control.mrac": "mrac_control.sim.loop",
    "mrac_control.analysis.diagram": "mrac_control.sim.diagram",
    "mrac_control.fast._inputs": "mrac_control.sim.inputs",
    # engine/: code generation, compiled integrator, generic runners
    "mrac_control.fast._codegen": "mrac_control.engine.codegen",
    "mrac_control.fast._dopri": "mrac_control.engine.dopri",
    "mrac_control.fast._engines": "mrac_control.engine.runners",
    "mrac_control.fast.checkpoint": "mrac_control.engine.checkpoint",
    "mrac_control.fast.response": "mrac_control.engine.response",
    "mrac_control.response": "mrac_control.sim.response",
    # twr/models/: the robots, their posture error, wheels, noise, limits
    "mrac_control.twr.kinematics": "mrac_control.twr.models.kinematics",
    "mrac_control.twr.posture": "mrac_control.twr.models.posture",
    "mrac_control.twr.wheels": "mrac_control.twr.models.wheels",
    "mrac_control.twr.noise": "mrac_control.twr.models.noise",
    "mrac_control.twr.schedule": "mrac_control.twr.models.schedule",
    "mrac_control.twr.robot": "mrac_control.twr.models.robot",
    "mrac_control.twr.dynamic": "mrac_control.twr.models.dynamic",
    "mrac_control.twr.velocity_mrac": "mrac_control.twr.models.velocity_mrac",
    "mrac_control.twr.cascade": "mrac_control.twr.models.cascade",
    "mrac_control.twr.robot_a": "mrac_control.twr.models.robot_a",
    "mrac_control.twr.limits": "mrac_control.twr.models.limits",
    "mrac_control.twr.bullet_world": "mrac_control.twr.models.bullet_world",
    # twr/control/: the controllers, their registry and command chain
    "mrac_control.twr.controllers": "mrac_control.twr.control.registry",
    "mrac_control.twr.controller_blocks":
        "mrac_control.twr.control.controller_blocks",
    "mrac_control.twr.command": "mrac_control.twr.control.command",
    "mrac_control.twr.antiwindup": "mrac_control.twr.control.antiwindup",
    "mrac_control.twr.inner_loop": "mrac_control.twr.control.inner_loop",
    "mrac_control.twr.baselines": "mrac_control.twr.control.baselines",
    "mrac_control.twr.integral": "mrac_control.twr.control.integral",
    "mrac_control.twr.adaptive_variants":
        "mrac_control.twr.control.adaptive_variants",
    # twr/metrics/, twr/plots/: what a response says, and its figures
    "mrac_control.analysis.signals": "mrac_control.twr.metrics.signals",
    "mrac_control.analysis.metrics": "mrac_control.twr.metrics.tracking",
    "mrac_control.analysis.summary": "mrac_control.twr.metrics.summary",
    "mrac_control.analysis.true_error": "mrac_control.twr.metrics.true_error",
    "mrac_control.analysis.plots": "mrac_control.twr.plots.responses",
    "mrac_control.analysis.robot_plots": "mrac_control.twr.plots.robot",
    # twr/batch/, twr/sweeps/: many runs of the generated loop
    "mrac_control.fast._runs": "mrac_control.twr.batch._runs",
    "mrac_control.fast.batch": "mrac_control.twr.batch.simulate",
    "mrac_control.fast.batch_response": "mrac_control.twr.batch.response",
    "mrac_control.fast.fused": "mrac_control.twr.batch.fused",
    "mrac_control.fast.variants": "mrac_control.twr.sweeps.variants",
    "mrac_control.fast.sweeps": "mrac_control.twr.sweeps.grid",
    # twr/studies/: the studies (mrac_control.fast.uncertainty, the same
    # study on the batch path, was merged into its engine argument)
    "mrac_control.analysis.uncertainty":
        "mrac_control.twr.studies.uncertainty",
    "mrac_control.analysis.sample_time":
        "mrac_control.twr.studies.sample_time",
    "mrac_control.analysis.comparison": "mrac_control.twr.studies.comparison",
    "mrac_control.analysis.husky": "mrac_control.twr.studies.husky",
    "mrac_control.analysis.husky_study":
        "mrac_control.twr.studies.husky_study",
}

#: New packages and the text of their ``__init__.py`` (written if missing).
PACKAGES = {
    "mrac_control.kernel": '''\
"""Block equations as plain functions on numbers (layer 1).

The lowest layer of the package above its private utilities: each
block's arithmetic written once as numba-compilable functions on floats
and arrays (`Kernel`, `kernel_system`; the adaptive law's equations in
``law_equations``; optional numba in ``jit``), so that python-control's
blocks and the compiled fast paths call the very same functions. It
imports nothing else of the package.
"""

from .kernel import Kernel as Kernel
from .kernel import kernel_system as kernel_system
from .kernel import kernel_of as kernel_of
from .kernel import with_param_prefix as with_param_prefix
from .kernel import pack_linear as pack_linear
from .kernel import linear_update as linear_update
from .kernel import linear_output as linear_output

__all__ = ["Kernel", "kernel_system", "kernel_of", "with_param_prefix",
           "pack_linear", "linear_update", "linear_output"]
''',
    "mrac_control.blocks": '''\
"""The generic MRAC blocks (layer 2).

Reference models, the adaptive law and its family (indirect, MIT rule,
L1, concurrent learning), uncertainty features, robust modifications,
gains as states and the discretisation of a law: factories that return
plain python-control systems built on the equations of
`mrac_control.kernel`. They use the design tools of
`mrac_control.design` and run no simulation. The public names are
re-exported by `mrac_control`.
"""

__all__ = []
''',
    "mrac_control.design": '''\
"""Design tools of the MRAC blocks (layer 2).

The matching condition and its ideal gains, matched reference models,
the Lyapunov function along a response, the report of a reference model
and the LQR gain used by the designs: computations on the blocks'
matrices that sit beside `mrac_control.blocks` and run no simulation.
The public names are re-exported by `mrac_control`.
"""

__all__ = []
''',
    "mrac_control.sim": '''\
"""Simulation of MRAC loops (layer 3).

The closed loop and its guarded simulation (divergence guards and their
`DivergenceError`), sampled loops under a zero-order hold, the
concurrent-learning response, the inputs of a run and the block diagram
of a loop: the services that run the blocks of `mrac_control.blocks`.
The public names are re-exported by `mrac_control`.
"""

__all__ = []
''',
    "mrac_control.engine": '''\
"""Generated code and the compiled integrator (layer 3).

Beside `mrac_control.sim`: the code generator that fuses a loop's
kernels into one right-hand side, the Dormand-Prince template compiled
with it, the engines that run the generated code (numba or Python) and
the checkpointed runner of chunks. Generic in the loop; the robot's
batches and sweeps on top of it live in `mrac_control.twr.batch` and
`mrac_control.twr.sweeps`.
"""

__all__ = []
''',
}

#: Files that name modules by their path relative to the package
#: (``"law_kernel.py"``, ``"fast/_inputs.py"``) in quoted strings.
PACKAGE_RELATIVE_PATHS = ("tests/mutation/mutate.py",)

#: Suffixes of the text files whose references are rewritten.
TEXT_SUFFIXES = {".py", ".md", ".rst", ".ipynb", ".toml", ".cfg", ".txt",
                 ".json", ".ini", ".yml", ".yaml", ".in"}

#: Files never rewritten (this script names the old modules on purpose).
SKIP = {"tools/relayout.py"}


# --- names and paths -------------------------------------------------------

def module_file(module):
    """Path (relative to the repository) of a dotted module's file."""
    return pathlib.Path(*module.split(".")).with_suffix(".py")


def package_init(package):
    return pathlib.Path(*package.split(".")) / "__init__.py"


def module_of(path):
    """(dotted module, is a package) of a file under the package."""
    parts = list(path.with_suffix("").parts)
    if parts[-1] == "__init__":
        return ".".join(parts[:-1]), True
    return ".".join(parts), False


def existing_modules(root):
    """Dotted names of every module and package under the package."""
    names = set()
    for path in (root / PACKAGE).rglob("*.py"):
        names.add(module_of(path.relative_to(root))[0])
    return names


def public_names(root, package):
    """Names a package binds in its ``__init__`` (imports and __all__)."""
    path = root / package_init(package)
    if not path.exists():
        return set()
    names = set()
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.ImportFrom):
            names.update(a.asname or a.name for a in node.names)
        elif isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == "__all__"
                for t in node.targets):
            try:
                names.update(ast.literal_eval(node.value))
            except ValueError:
                pass
    return names


def bound_names(path):
    """Names a module binds at its top level (also under if/try)."""
    names, todo = set(), list(ast.parse(path.read_text(
        encoding="utf-8")).body)
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef,
                             ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((a.asname or a.name).split(".")[0]
                         for a in node.names)
        elif isinstance(node, (ast.Assign, ast.AnnAssign, ast.AugAssign)):
            targets = (node.targets if isinstance(node, ast.Assign)
                       else [node.target])
            for target in targets:
                names.update(n.id for n in ast.walk(target)
                             if isinstance(n, ast.Name))
        elif isinstance(node, (ast.If, ast.Try, ast.With)):
            for field in ("body", "orelse", "finalbody", "handlers"):
                todo += getattr(node, field, [])
        elif isinstance(node, ast.ExceptHandler):
            todo += node.body
    return names


def parent(module):
    return module.rpartition(".")[0]


def resolve(module, is_package, level, name):
    """Absolute module of ``from <level dots><name> import`` in `module`."""
    base = module.split(".") if is_package else module.split(".")[:-1]
    if level > len(base):
        return None
    base = base[:len(base) - level + 1]
    return ".".join(base + ([name] if name else []))


def relative(target, module, is_package):
    """``.x.y`` spelling of absolute `target` from inside `module`."""
    base = module.split(".") if is_package else module.split(".")[:-1]
    parts = target.split(".")
    common = 0
    while (common < min(len(base), len(parts))
           and base[common] == parts[common]):
        common += 1
    return "." * (len(base) - common + 1) + ".".join(parts[common:])


# --- phase 1: moves --------------------------------------------------------

def git(root, *args, check=True):
    return subprocess.run(["git", *args], cwd=root, check=check,
                          capture_output=True, text=True)


def tracked(root, path):
    return git(root, "ls-files", "--error-unmatch", str(path),
               check=False).returncode == 0


def ensure_packages(root, package, dry):
    """Create the ``__init__.py`` of `package` and its parents if missing."""
    made = []
    parts = package.split(".")
    for k in range(2, len(parts) + 1):
        name = ".".join(parts[:k])
        init = root / package_init(name)
        if init.exists():
            continue
        made.append(str(init.relative_to(root)))
        if dry:
            continue
        init.parent.mkdir(parents=True, exist_ok=True)
        text = PACKAGES.get(name)
        if text is None:
            text = f'"""The ``{name}`` package."""\n\n__all__ = []\n'
        init.write_text(text, encoding="utf-8")
        git(root, "add", str(init.relative_to(root)))
    return made


def move(root, dry=False):
    """Phase 1: ``git mv`` each mapped module still at its old path."""
    done = []
    for package in PACKAGES:
        done += [f"create {p}" for p in ensure_packages(root, package, dry)]
    for old, new in MOVES.items():
        src, dst = module_file(old), module_file(new)
        if not (root / src).is_file():
            continue
        if (root / dst).exists():
            sys.exit(f"both {src} and {dst} exist: merge them by hand, "
                     f"then rerun")
        done += [f"create {p}"
                 for p in ensure_packages(root, parent(new), dry)]
        done.append(f"move {src} -> {dst}")
        if dry:
            continue
        if tracked(root, src):
            git(root, "mv", str(src), str(dst))
        else:
            (root / src).rename(root / dst)
            git(root, "add", str(dst))
    return done


# --- phase 2: imports ------------------------------------------------------

class Context:
    """What the rewriting of one tree needs to know."""

    def __init__(self, root):
        self.root = root
        self.existing = existing_modules(root)
        self.back = {new: old for old, new in MOVES.items()}
        self.publics = {}
        self.bound = {}
        self.left = []          # (file, line, text) left alone, for the report

    def public(self, package):
        if package not in self.publics:
            self.publics[package] = public_names(self.root, package)
        return self.publics[package]

    def is_module(self, name):
        return name in self.existing

    def defines(self, module, name):
        """Whether ``from module import name`` finds `name`."""
        if name == "*" or f"{module}.{name}" in self.existing:
            return True
        if module not in self.bound:
            path = self.root / module_file(module)
            if not path.exists():
                path = self.root / package_init(module)
            self.bound[module] = bound_names(path)
        return name in self.bound[module]

    def mapped(self, target, names):
        """New module for `target` imported with `names`, or None."""
        if target in MOVES:
            if self.is_module(target) and names and all(
                    self.is_module(f"{target}.{n}") for n in names):
                return None     # ``from <package now> import <submodule>``
            return MOVES[target]
        return None


def _offset(lines, lineno, col):
    """Character offset of (line, UTF-8 byte column) in the file."""
    line = lines[lineno - 1]
    return (sum(len(text) for text in lines[:lineno - 1])
            + len(line.encode("utf-8")[:col].decode("utf-8", "replace")))


def _segment(lines, node):
    """(start offset, text) of `node` in the file given as `lines`."""
    start = _offset(lines, node.lineno, node.col_offset)
    end = _offset(lines, node.end_lineno, node.end_col_offset)
    return start, "".join(lines)[start:end]


FROM = re.compile(r"from\s+(\.*[\w.]*)\s+import\s+")


def rewrite_import_from(ctx, node, module, is_package, old_module):
    """How to rewrite `node`: None, ``("module", text)`` for its module
    part, or ``("groups", [(module text, names), ...])`` for the whole
    statement (``from base import a, b`` naming moved modules)."""
    names = [a.name for a in node.names]
    if node.level == 0:
        target = node.module or ""
        if target != PACKAGE and not target.startswith(PACKAGE + "."):
            return None
        new = ctx.mapped(target, names)
        if new is not None:
            return "module", new
        return _submodule_names(ctx, target, node, module, is_package)
    if module is None:
        return None
    written = "." * node.level + (node.module or "")
    places = [module] + ([old_module] if old_module != module else [])
    for place in places:    # the new place first, then the old one
        target = resolve(place, is_package, node.level, node.module)
        if target is None:
            continue
        new = ctx.mapped(target, names)
        if (new is None and ctx.is_module(target) and place != places[-1]
                and not all(ctx.defines(target, n) for n in names)):
            continue        # valid only from the old place
        if new is None and ctx.is_module(target):
            groups = _submodule_names(ctx, target, node, module, is_package)
            if groups is not None:
                return groups
            new = target
        if new is not None:
            spelled = relative(new, module, is_package)
            return None if spelled == written else ("module", spelled)
    ctx.left.append((module, node.lineno, f"unresolved: from {written}"))
    return None


def _submodule_names(ctx, base, node, module, is_package):
    """``from base import a, b`` where a or b is a moved module."""
    public = ctx.public(base)
    groups = {}                 # new base -> names, in the order written
    for alias in node.names:
        full = f"{base}.{alias.name}"
        if (full in MOVES and not ctx.is_module(full)
                and alias.name not in public):
            new_base, leaf = MOVES[full].rpartition(".")[::2]
            asname = alias.asname or (alias.name if leaf != alias.name
                                      else None)
        else:
            new_base, leaf, asname = base, alias.name, alias.asname
        groups.setdefault(new_base, []).append(
            f"{leaf} as {asname}" if asname else leaf)
    if list(groups) == [base]:
        return None
    spell = ((lambda name: name) if node.level == 0 else
             (lambda name: relative(name, module, is_package)))
    return "groups", [(spell(b), names) for b, names in groups.items()]


def rewrite_python(ctx, text, relpath):
    """Rewrite the imports and ``__module__`` strings of one Python file."""
    try:
        tree = ast.parse(text)
    except SyntaxError:
        print(f"not parsed, imports not rewritten: {relpath}")
        return text
    module = is_package = None
    if relpath.parts[0] == PACKAGE:
        module, is_package = module_of(relpath)
    old_module = ctx.back.get(module, module)
    lines = text.splitlines(keepends=True)
    edits = []                              # (start, end, replacement)
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            how = rewrite_import_from(ctx, node, module, is_package,
                                      old_module)
            if how is None:
                continue
            start, segment = _segment(lines, node)
            match = FROM.match(segment)
            if match is None:
                continue
            if how[0] == "module":
                edits.append((start + match.start(1), start + match.end(1),
                              how[1]))
                continue
            groups = how[1]
            if len(groups) == 1:
                base, names = groups[0]
                edits.append((start + match.start(1), start + match.end(1),
                              base))
                edits.append((start + match.end(), start + len(segment),
                              ", ".join(names)))
            else:               # one statement per new package
                indent = "\n" + " " * node.col_offset
                edits.append((start, start + len(segment), indent.join(
                    f"from {base} import {', '.join(names)}"
                    for base, names in groups)))
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name not in MOVES:
                    continue
                if ctx.is_module(alias.name) and not alias.asname:
                    ctx.left.append((relpath, node.lineno,
                                     f"import {alias.name}"))
                    continue
                start, segment = _segment(lines, node)
                at = re.search(rf"(?<![\w.]){re.escape(alias.name)}(?![\w.])",
                               segment)
                if at:
                    edits.append((start + at.start(), start + at.end(),
                                  MOVES[alias.name]))
        elif isinstance(node, ast.ClassDef):
            edits += _module_strings(ctx, lines, node)
    edits += _sibling_files(ctx, lines, tree, module, old_module)
    return _apply(text, edits)


def _module_strings(ctx, lines, cls):
    edits = []
    for stmt in cls.body:
        if not (isinstance(stmt, ast.Assign)
                and any(isinstance(t, ast.Name) and t.id == "__module__"
                        for t in stmt.targets)
                and isinstance(stmt.value, ast.Constant)
                and stmt.value.value in MOVES):
            continue
        new = (PACKAGE if cls.name in ctx.public(PACKAGE)
               else MOVES[stmt.value.value])
        start, segment = _segment(lines, stmt.value)
        quote = segment[0] if segment[0] in "\"'" else '"'
        edits.append((start, start + len(segment), f"{quote}{new}{quote}"))
    return edits


def _sibling_files(ctx, lines, tree, module, old_module):
    """``"_dopri.py"`` in a moved file: the sibling's new file name."""
    if module is None or module == old_module:
        return []
    edits = []
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Constant) and isinstance(node.value, str)
                and re.fullmatch(r"\w+\.py", node.value)):
            continue
        sibling = f"{parent(old_module)}.{node.value[:-3]}"
        new = MOVES.get(sibling)
        if new is None or ctx.is_module(sibling):
            continue
        if parent(new) != parent(module):
            ctx.left.append((module, node.lineno,
                             f"file name {node.value!r} moved elsewhere"))
            continue
        start, segment = _segment(lines, node)
        quote = segment[0]
        edits.append((start, start + len(segment),
                      f"{quote}{new.rpartition('.')[2]}.py{quote}"))
    return edits


def _apply(text, edits):
    for start, end, new in sorted(set(edits), reverse=True):
        text = text[:start] + new + text[end:]
    return text


# --- phase 2: text ---------------------------------------------------------

def text_rules(ctx):
    """(pattern, replacement) of the dotted and file paths, longest first."""
    new_names = set(MOVES.values()) | ctx.existing
    rules, kept = [], []
    for old in sorted(MOVES, key=len, reverse=True):
        new = MOVES[old]
        dotted = re.compile(rf"(?<![\w.]){re.escape(old)}(?!\w)")
        leaf = old.rpartition(".")[2]
        still_valid = (any(dotted.search(name) for name in new_names)
                       or leaf in ctx.public(parent(old)))
        if still_valid:
            kept.append(old)
        else:
            rules.append((dotted, new))
        path = str(module_file(old))
        rules.append((re.compile(rf"(?<![\w.]){re.escape(path)}(?!\w)"),
                      str(module_file(new))))
    return rules, kept


def package_relative_rules():
    rules = []
    for old in sorted(MOVES, key=len, reverse=True):
        src = module_file(old).relative_to(PACKAGE).as_posix()
        dst = module_file(MOVES[old]).relative_to(PACKAGE).as_posix()
        rules.append((re.compile(rf"(?<=[\"']){re.escape(src)}(?=[\"'])"),
                      dst))
    return rules


def rewrite_text(text, rules):
    for pattern, new in rules:
        text = pattern.sub(new, text)
    return text


def repository_files(root):
    out = git(root, "ls-files", "-co", "--exclude-standard").stdout
    for name in out.splitlines():
        path = pathlib.Path(name)
        if (name not in SKIP and path.suffix in TEXT_SUFFIXES
                and (root / path).is_file()):
            yield path


def rewrite(root, dry=False):
    """Phase 2: rewrite every reference to an old module."""
    ctx = Context(root)
    rules, kept = text_rules(ctx)
    relative_rules = package_relative_rules()
    changed = []
    for relpath in repository_files(root):
        path = root / relpath
        try:
            original = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        text = original
        if relpath.suffix == ".py":
            text = rewrite_python(ctx, text, relpath)
        text = rewrite_text(text, rules)
        if relpath.as_posix() in PACKAGE_RELATIVE_PATHS:
            text = rewrite_text(text, relative_rules)
        if text != original:
            changed.append(str(relpath))
            if not dry:
                path.write_text(text, encoding="utf-8")
    return changed, kept, ctx.left


def left_in_text(root, kept):
    """Lines that still name a kept (still valid) old path, for review."""
    found = []
    for old in kept:
        pattern = re.compile(rf"(?<![\w.]){re.escape(old)}(?![\w.])")
        for relpath in repository_files(root):
            try:
                lines = (root / relpath).read_text(
                    encoding="utf-8").splitlines()
            except UnicodeDecodeError:
                continue
            found += [(str(relpath), k + 1, old)
                      for k, line in enumerate(lines) if pattern.search(line)]
    return found


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="print what would change, change nothing")
    parser.add_argument("--verbose", action="store_true",
                        help="list the lines that still name an old path "
                             "that stays valid")
    args = parser.parse_args(argv)
    root = pathlib.Path(git(pathlib.Path.cwd(), "rev-parse",
                            "--show-toplevel").stdout.strip())
    unmerged = git(root, "diff", "--name-only", "--diff-filter=U").stdout
    if unmerged.strip():
        sys.exit("unmerged files: resolve them first. For a file this "
                 "script moved or rewrote, taking the other side's version "
                 "(git checkout --theirs FILE && git add FILE) and "
                 "rerunning gives the file with both changes:\n" + unmerged)
    moves = move(root, dry=args.check)
    for line in moves:
        print(line)
    if args.check and moves:
        print("(rerun without --check to see the rewrites after the moves)")
        return
    changed, kept, left = rewrite(root, dry=args.check)
    for name in changed:
        print(f"{'would rewrite' if args.check else 'rewrite'} {name}")
    for where, line, what in left:
        print(f"left alone: {where}:{line}: {what}")
    valid = left_in_text(root, kept)
    if args.verbose:
        for where, line, what in valid:
            print(f"still valid, left alone: {where}:{line}: {what}")
    elif valid:
        print(f"{len(valid)} lines name {', '.join(kept)}, which stay "
              f"valid (a package or a re-exported name): left alone "
              f"(--verbose lists them)")
    if not moves and not changed:
        print("nothing to do")


if __name__ == "__main__":
    main()
