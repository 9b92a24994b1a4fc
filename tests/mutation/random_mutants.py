"""Random mutation check: seeded mutants over every line of the package.

Not collected by pytest. Where ``mutate.py`` plants hand-picked bugs,
this script enumerates every mutation site of the package with `ast`
and draws a seeded, stratified sample of them, so the score does not
depend on who chose the mutants. The operators:

- ``binop``: ``+ <-> -``, ``* <-> /``, ``** -> *``, ``// -> /``,
  ``% -> *``, ``@`` kept; augmented assignments the same way;
- ``compare``: ``< <-> <=``, ``> <-> >=``, ``== <-> !=``,
  ``in <-> not in``, ``is <-> is not``;
- ``boolop``: ``and <-> or``;
- ``constant``: a float times 1.05, an int plus one (not in an index);
- ``sign``: a unary minus dropped, ``not`` dropped;
- ``index``: an integer index or slice bound plus or minus one;
- ``delete``: a simple statement (assignment, call, raise) replaced by
  ``pass``.

Strings, f-strings, docstrings, annotations and ``__all__`` are left
alone, except the code templates of `TEMPLATES` (the compiled
integrator's source, a string that every generated loop module
compiles): their text is parsed and mutated as code, each mutant
checked to parse as a template too. Each mutant is one textual replacement at the node's position
(the rest of the file is unchanged), checked to parse and to change the
syntax tree. It is run like ``mutate.py``'s: in a scratch copy of the
repository, one at a time, with ``python -m pytest -x -q -m "not slow"``
on the test files of its module (`tests_for`; the targeted ones first,
in a run of their own, see `run_one`) and a per-mutant timeout:

- ``caught``: the tests failed; ``timeout``: they ran past the timeout
  (counted apart); ``error``: pytest could not run them (a mutant that
  breaks the import is reported so, and counts as caught);
- ``survived``: they passed (or the module has no test files);
  `EQUIVALENT` says why for those that cannot be caught (the change
  does not alter behaviour; counted apart also when they timed out),
  `LEFT` why the others have no test yet.

The sample: every module gets a share of it in proportion to its number
of sites, times `ISSUE_WEIGHT` for the modules of the issue the seed was
drawn for (`ISSUE_MODULES`: seed 20 for issue 20's table, seed 30 for
issue 30's areas); a seeded draw within each module; the whole shuffled,
so that any prefix of it is itself a stratified random sample.

Run from the repository root with the package's venv::

    python tests/mutation/random_mutants.py --list-sites      # sites, test files
    python tests/mutation/random_mutants.py --before --sample 160 --seed 20
    python tests/mutation/random_mutants.py --sample 160 --seed 20 --part 2/4
    python tests/mutation/random_mutants.py --rerun survived  # after new tests
    python tests/mutation/random_mutants.py --rerun open      # and timeouts
    python tests/mutation/random_mutants.py --report
    python tests/mutation/random_mutants.py --results \
        tests/mutation/random-results-30.json --before --sample 100 --seed 30

``--before`` leaves out the test files that ``main`` does not have (the
score before new tests); a re-run records the first status as
``before``. The sample of a seed is fixed; parts split it into
interleaved slices, ``--limit N`` stops after N mutants, and mutants
already in the results file are skipped, so the same command continues
an interrupted run. Results: ``tests/mutation/random-results.json``
(issue 20's sample, seed 20), or the file of ``--results`` (issue 30's,
seed 30: ``random-results-30.json``); each file has its own sample.
"""

import argparse
import ast
import collections
import copy
import itertools
import json
import os
import pathlib
import random
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from mutate import MUTANTS, run_planted, scratch_copy  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "mrac_control"
RESULTS = pathlib.Path(__file__).with_name("random-results.json")
#: The results file of this run (``--results``; default `RESULTS`).
RESULTS_FILE = [RESULTS]

#: The modules weighted by `ISSUE_WEIGHT` in the sample of a seed: for
#: seed 20 those of issue 20's table of survivors (and the one that timed
#: out); for seed 30 those of issue 30's areas (the guards' state bound
#: and NaN report, checkpoint rows and fingerprints, the MIT and indirect
#: laws' gain declarations, the PI loop's conditional integration, the
#: adaptive inner loop, the L1 bound, the MRAC variants' run-time gains,
#: the integrator's step-size control). Other seeds: the latest issue's.
ISSUE_MODULES = {
    20: ("blocks/discrete.py", "twr/studies/sample_time.py",
         "blocks/indirect.py", "sim/guards.py", "sim/_watch.py",
         "sim/_sampling.py", "blocks/l1.py", "twr/models/dynamic.py",
         "engine/checkpoint.py", "_validation.py",
         "twr/control/adaptive_variants.py", "engine/dopri.py"),
    30: ("sim/guards.py", "sim/_watch.py", "engine/checkpoint.py",
         "engine/checkpoint_file.py", "twr/sweeps/fingerprint.py",
         "blocks/mit_rule.py", "blocks/indirect.py",
         "twr/control/inner_loop.py", "twr/control/inner_adaptive.py",
         "blocks/l1.py", "twr/control/adaptive_variants.py",
         "engine/dopri.py"),
}
#: The weight of a seed's `ISSUE_MODULES` (issue 30's: about half the
#: sample in its areas).
ISSUE_WEIGHT = {20: 4.0, 30: 6.0}
#: Code kept in a string and compiled elsewhere: module -> names of the
#: module-level string constants mutated as code.
TEMPLATES = {"engine/dopri.py": ("RK45_SOURCE", "DRIVER"),
             "engine/dop853.py": ("SOURCE",)}
#: Modules not sampled: re-exports, and code that needs pybullet.
SKIP = ("__init__.py", "__main__.py", "cli/bullet.py", "twr/bullet.py",
        "twr/physics/bullet_world.py", "twr/physics/mujoco_world.py")
#: Test files of a module where the name heuristic of `tests_for` misses.
TESTS = {
    "_validation.py": ("test_validation", "test_bad_input", "test_value_checks"),
    "_memory.py": ("test_memory_budget",),
    "sim/guards.py": ("test_divergence", "test_bad_input",
                      "test_guards"),
    "sim/_watch.py": ("test_divergence", "test_long_horizon",
                      "test_guards"),
    "sim/_sampling.py": ("test_sampled", "test_twr_digital"),
    "sim/sampled.py": ("test_sampled", "test_twr_digital"),
    "twr/sampled.py": ("test_twr_digital",),
    "twr/studies/sample_time.py": ("test_sample_time_study",),
    "twr/models/dynamic.py": ("test_dynamic_robot",),
    "twr/models/cascade.py": ("test_dynamic_robot",),
    "twr/control/adaptive_variants.py": ("test_adaptation_controllers",),
    "engine/checkpoint.py": ("test_checkpoint",),
    "twr/batch/_runs.py": ("test_fast_batch", "test_batch"),
    "twr/physics/recorder.py": ("test_run",),
    "engine/checkpoint_file.py": ("test_checkpoint",),
    "twr/sweeps/fingerprint.py": ("test_fingerprint", "test_checkpoint"),
    "engine/dopri.py": ("test_fast_independent", "test_fast_early_stage"),
    "engine/dop853.py": ("test_dop853", "test_batch_dop853"),
    "blocks/gains.py": ("test_state_feedback", "test_adaptive_law"),
    "blocks/law.py": ("test_adaptive_law", "test_state_feedback",
                      "test_features"),
    "kernel/kernel.py": ("test_linear_block", "test_user_kernel"),
    "kernel/law_equations.py": ("test_adaptive_law", "test_modifications",
                                "test_features"),
    "engine/runners.py": ("test_fast_early_stage", "test_fast_independent",
                          "test_divergence", "test_batch"),
    "sim/history.py": ("test_concurrent", "test_response_data"),
    "cli/options.py": ("test_analysis_and_cli", "test_cli_compare"),
    "twr/guards.py": ("test_safe_defaults",),
    "twr/plots/responses.py": ("test_plots",),
    "twr/batch/response.py": ("test_batch_response", "test_batch"),
    "sim/response.py": ("test_simulate",),
    "twr/batch/simulate.py": ("test_batch",),
    "twr/plots/robot.py": ("test_plots",),
    "twr/studies/comparison.py": ("test_plots",),
}
MAX_TESTS = 3

#: Survivors that no test can catch: the change does not alter what the
#: code computes or reports (mutant id: why).
EQUIVALENT = {
    "engine/runners.py:158:23:sign":
        "`which` starts at -1 or 1: either engine then writes which[i] of "
        "every run (dopri.integrate_run / solve_run), so the start value "
        "is never read",
    "engine/codegen.py:382:49:constant":
        "the header check only decides whether one structure-specialised "
        "module serves all rows; comparing one more entry can only refuse "
        "the specialisation, and the specialised and general modules "
        "compute the same numbers (tests/kernel/test_layout.py)",
    "_validation.py:274:67:constant":
        "the 1.0 of check_hurwitz's margin for an empty matrix (`if A.size "
        "else 1.0`): an empty A has no eigenvalues, so no margin is used",
    "blocks/discrete.py:198:42:index":
        "the empty C of a static gain, (p, 0) or (m, 0): python-control "
        "reshapes an empty C to D's rows, so the system is the same",
    "blocks/l1.py:78:29:constant":
        "Omega's slice x[n:n + m (n + 2)] runs past the predictor's state, "
        "which ends with Omega: numpy clamps it, so the same entries are "
        "read (no longer equivalent once states follow Omega)",
    "sim/diagram.py:477:51:constant":
        "z-order 5 or 6 of the input labels: either is above every other "
        "artist of the diagram (at most 4), so the drawing is the same",
    # seed 30 (issue 30)
    "examples/rohrs.py:315:28:index#2":
        "K2[0, -1] for K2[0, 0]: Rohrs' law has one reference input "
        "(K2 is 1 x 1 at each time), so index -1 is index 0",
    "engine/codegen.py:510:17:constant":
        "the header comment (version, digest of the equations) as the "
        "module's second line instead of its first: it is still in the "
        "text, whose digest names the module and which numba's cache "
        "checks, so a changed equation still compiles anew",
    "engine/dopri.py:256:9:compare":
        "`elif h_abs < min_step: h_abs = min_step` with <=: at equality "
        "it assigns h_abs the value it has (NaN fails both)",
    "engine/checkpoint_file.py:198:7:compare":
        "rows_of re-reads the file's fingerprint when given one: every "
        "caller (run_chunks, read_checkpoint) passes the fingerprint "
        "read_frame read from that same file, so it is the same one",
    "twr/control/inner_adaptive.py:273:17:constant":
        "`inside = 1.0` -> 1.05 in adaptive_loop_update: without limits "
        "it is read only by `inside < 1.0` (false for both); with limits "
        "it is set by _inside() before it is read",
}

_BINOP = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div,
          ast.Div: ast.Mult, ast.Pow: ast.Mult, ast.FloorDiv: ast.Div,
          ast.Mod: ast.Mult}
_CMP = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt,
        ast.Eq: ast.NotEq, ast.NotEq: ast.Eq, ast.In: ast.NotIn,
        ast.NotIn: ast.In, ast.Is: ast.IsNot, ast.IsNot: ast.Is}
_SYMBOL = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/",
           ast.Pow: "**", ast.FloorDiv: "//", ast.Mod: "%", ast.Lt: "<",
           ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==",
           ast.NotEq: "!=", ast.In: "in", ast.NotIn: "not in", ast.Is: "is",
           ast.IsNot: "is not", ast.And: "and", ast.Or: "or"}


def _skipped_nodes(tree):
    """Nodes whose subtrees are not mutated (strings, annotations...)."""
    skip = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.JoinedStr):
            skip.update(map(id, ast.walk(node)))
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for arg in (*node.args.args, *node.args.kwonlyargs,
                        *node.args.posonlyargs, node.args.vararg,
                        node.args.kwarg):
                if arg is not None and arg.annotation is not None:
                    skip.update(map(id, ast.walk(arg.annotation)))
            if node.returns is not None:
                skip.update(map(id, ast.walk(node.returns)))
            skip.update(id(n) for d in node.decorator_list
                        for n in ast.walk(d))
        elif isinstance(node, ast.AnnAssign):
            skip.update(map(id, ast.walk(node.annotation)))
        elif isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == "__all__"
                for t in node.targets):
            skip.update(map(id, ast.walk(node)))
    return skip


def _docstring(node):
    return (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
            and isinstance(node.value.value, str))


def _variants(node, parent):
    """(operator, description, replacement node) for one node."""
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOP:
        new = copy.copy(node)
        new.op = _BINOP[type(node.op)]()
        yield "binop", f"{_SYMBOL[type(node.op)]} -> {_SYMBOL[type(new.op)]}", new
    elif isinstance(node, ast.Compare):
        for k, op in enumerate(node.ops):
            if type(op) in _CMP:
                new = copy.copy(node)
                new.ops = list(node.ops)
                new.ops[k] = _CMP[type(op)]()
                yield ("compare", f"{_SYMBOL[type(op)]} -> "
                       f"{_SYMBOL[type(new.ops[k])]}", new)
    elif isinstance(node, ast.BoolOp):
        new = copy.copy(node)
        new.op = ast.Or() if isinstance(node.op, ast.And) else ast.And()
        yield "boolop", f"{_SYMBOL[type(node.op)]} -> {_SYMBOL[type(new.op)]}", new
    elif isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.Not)):
        yield "sign", f"{'-' if isinstance(node.op, ast.USub) else 'not'} dropped", node.operand
    elif (isinstance(node, ast.Constant) and type(node.value) in (int, float)
            and not isinstance(parent, ast.UnaryOp)):
        index = _is_index(node, parent)
        if index:
            for d in (1, -1):
                yield "index", f"{node.value} -> {node.value + d}", ast.Constant(node.value + d)
        elif isinstance(node.value, float) and node.value != 0.0:
            yield "constant", f"{node.value!r} -> {node.value * 1.05!r}", \
                ast.Constant(node.value * 1.05)
        elif isinstance(node.value, int):
            yield "constant", f"{node.value} -> {node.value + 1}", ast.Constant(node.value + 1)


def _is_index(node, parent):
    return isinstance(node.value, int) and (
        isinstance(parent, ast.Slice)
        or (isinstance(parent, ast.Subscript) and parent.slice is node)
        or (isinstance(parent, ast.Tuple) and getattr(parent, "_in_index", False)))


def _mark_parents(tree):
    parents = {}
    for node in ast.walk(tree):
        for child in ast.iter_child_nodes(node):
            parents[id(child)] = node
        if isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Tuple):
            node.slice._in_index = True
    return parents


def _offsets(text):
    starts = [0]
    for line in text.splitlines(keepends=True):
        starts.append(starts[-1] + len(line))
    return starts


def _byte_col(line, col):
    """ast columns are UTF-8 byte offsets; turn one into a str index."""
    return len(line.encode()[:col].decode(errors="ignore"))


def _templates(relpath, text, tree):
    """(start, first line, text) of each code template of the module: a
    string literal whose text is its source text (no escapes), starting
    on the line after its opening quotes."""
    starts = _offsets(text)
    for node in tree.body:
        if not (isinstance(node, ast.Assign) and len(node.targets) == 1
                and isinstance(node.targets[0], ast.Name)
                and node.targets[0].id in TEMPLATES.get(relpath, ())
                and isinstance(node.value, ast.Constant)
                and isinstance(node.value.value, str)):
            continue
        value = node.value
        head = starts[value.lineno - 1] + value.col_offset
        opening = text[head:head + 5]
        if opening not in ("'''\\\n", '"""\\\n'):
            raise ValueError(f"{relpath}: template {node.targets[0].id} "
                             f"must open with three quotes and a backslash")
        start = starts[value.lineno]
        if text[start:start + len(value.value)] != value.value:
            raise ValueError(f"{relpath}: template {node.targets[0].id} "
                             f"has escapes: its text is not its source")
        yield start, value.lineno, value.value


def _sites_in(text, tree):
    """(node, operator, change, start, end, new text) in one code text."""
    starts = _offsets(text)
    lines = text.splitlines(keepends=True)
    skip = _skipped_nodes(tree)
    parents = _mark_parents(tree)
    docstrings = {id(b[0]) for n in ast.walk(tree)
                  if isinstance(n, (ast.Module, ast.ClassDef, ast.FunctionDef,
                                    ast.AsyncFunctionDef))
                  for b in [n.body] if b and _docstring(b[0])}
    out = []
    for node in ast.walk(tree):
        if id(node) in skip or not hasattr(node, "lineno"):
            continue
        a = starts[node.lineno - 1] + _byte_col(lines[node.lineno - 1], node.col_offset)
        b = (starts[node.end_lineno - 1]
             + _byte_col(lines[node.end_lineno - 1], node.end_col_offset))
        if isinstance(node, ast.stmt):
            deletable = (ast.Assign, ast.AugAssign, ast.AnnAssign, ast.Expr,
                         ast.Raise)
            if isinstance(node, ast.AugAssign) and type(node.op) in _BINOP:
                new = copy.copy(node)
                new.op = _BINOP[type(node.op)]()
                out.append((node, "binop", f"{_SYMBOL[type(node.op)]}= -> "
                            f"{_SYMBOL[type(new.op)]}=", a, b, ast.unparse(new)))
            alone = (text[starts[node.lineno - 1]:a].strip() == ""
                     and text[b:starts[node.end_lineno]].split("#")[0].strip() == "")
            if (isinstance(node, deletable) and alone
                    and id(node) not in docstrings and not _docstring(node)):
                out.append((node, "delete", "statement -> pass", a, b, "pass"))
            continue
        if isinstance(node, ast.Constant) and isinstance(node.value, bool):
            continue
        for op, what, new in _variants(node, parents.get(id(node))):
            new_text = ast.unparse(new)
            if not isinstance(new, ast.Constant):
                new_text = f"({new_text})"
            elif isinstance(new.value, (int, float)) and new.value < 0:
                new_text = f"({new_text})"
            out.append((node, op, what, a, b, new_text))
    return out


def sites(relpath):
    """Every mutant of one module: dicts with id, position and new text
    (a mutant of a code template also with the template's span)."""
    text = (PACKAGE / relpath).read_text()
    lines = text.splitlines(keepends=True)
    tree = ast.parse(text)
    found = [(0, 0, None, item) for item in _sites_in(text, tree)]
    for start, line0, code in _templates(relpath, text, tree):
        span = (start, start + len(code))
        found += [(start, line0, span, item)
                  for item in _sites_in(code, ast.parse(code))]
    result = []
    seen = collections.Counter()
    for offset, line0, span, (node, op, what, a, b, new_text) in found:
        line = node.lineno + line0
        key = f"{relpath}:{line}:{node.col_offset}:{op}"
        seen[key] += 1
        if seen[key] > 1:
            key += f"#{seen[key]}"
        site = {"id": key, "file": "mrac_control/" + relpath,
                "line": line, "operator": op, "change": what,
                "start": a + offset, "end": b + offset, "new": new_text,
                "source": lines[line - 1].strip()}
        if span is not None:
            site["template"] = span
        result.append(site)
    return result


def valid(site, _dumps={}):
    """Whether a mutant parses and changes the syntax tree."""
    text = (ROOT / site["file"]).read_text()
    if site["file"] not in _dumps:
        _dumps[site["file"]] = ast.dump(ast.parse(text))
    mutated = text[:site["start"]] + site["new"] + text[site["end"]:]
    try:
        if "template" in site:      # the template's code must parse too
            a, b = site["template"]
            code = text[a:b]
            ast.parse(mutated[a:b - len(text) + len(mutated)])
            return ast.dump(ast.parse(code)) != ast.dump(ast.parse(
                mutated[a:b - len(text) + len(mutated)]))
        return ast.dump(ast.parse(mutated)) != _dumps[site["file"]]
    except SyntaxError:
        return False


def modules():
    return sorted(str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*.py")
                  if not any(str(p.relative_to(PACKAGE)).endswith(s) and (
                      "/" in s or p.name == s) for s in SKIP))


def _test_files():
    return sorted((ROOT / "tests").rglob("test_*.py"))


#: Test files left out by ``--before`` (set in `main`): those that
#: ``main`` does not have, i.e. the ones written for the survivors.
NEW_TESTS = set()


def new_test_files(ref="main"):
    """Test files of the work tree that `ref` does not have."""
    known = subprocess.run(["git", "ls-tree", "-r", "--name-only", ref,
                            "tests"], cwd=ROOT, capture_output=True,
                           text=True, check=True).stdout.split()
    return {str(f.relative_to(ROOT)) for f in _test_files()} - set(known)


_ADDED = set()


def tests_for(relpath, _cache={}):
    """The test files of a module: the ones of `TESTS` and of
    ``mutate.py``'s table, the ones named for it (``test_<stem>``
    always), then those that use its names
    most (at most `MAX_TESTS`; the contract tests, which import and check
    the whole package and take a minute, only where named)."""
    if not _cache:
        for f in _test_files():
            _cache[f] = f.read_text()
        # the heuristic sees only the files main has, so that a module's
        # files after new tests are its files before plus the new ones
        _ADDED.update(new_test_files())
    stem = pathlib.Path(relpath).stem.lstrip("_")
    chosen = []

    def add(path):
        rel = str(path.relative_to(ROOT)) if isinstance(path, pathlib.Path) else path
        if rel not in chosen and rel not in NEW_TESTS:
            chosen.append(rel)

    for name in TESTS.get(relpath, ()):
        add(next(f for f in _cache if f.stem == name))
    for mut in MUTANTS:
        if mut.path == "mrac_control/" + relpath:
            for t in mut.tests:
                add(t)
    named = [f for f in _cache if len(stem) > 2 and stem in f.stem
             and "contract" not in f.parts]
    for f in named:
        if f.stem == "test_" + stem or len(chosen) < MAX_TESTS:
            add(f)
    if len(chosen) < MAX_TESTS:
        tree = ast.parse((PACKAGE / relpath).read_text())
        names = {n.name for n in tree.body
                 if isinstance(n, (ast.FunctionDef, ast.ClassDef))
                 and not n.name.startswith("__")}
        if names:
            pattern = re.compile(r"\b(" + "|".join(map(re.escape, names)) + r")\b")
            score = sorted(((len(pattern.findall(t)), f)
                            for f, t in _cache.items()
                            if "contract" not in f.parts
                            and str(f.relative_to(ROOT)) not in _ADDED),
                           key=lambda s: (-s[0], str(s[1])))
            for count, f in score:
                if count == 0 or len(chosen) >= MAX_TESTS:
                    break
                add(f)
    # the new (fast, targeted) files first: with -x a kill ends the run
    chosen.sort(key=lambda t: t not in _ADDED)
    return [t for t in chosen if t not in NEW_TESTS]


def all_sites():
    return {mod: sites(mod) for mod in modules()}


def sample(n, seed, table=None):
    """A stratified sample of `n` mutants: a share of `n` for each module
    in proportion to its number of sites times its weight (largest
    remainder), then a seeded draw within each module."""
    table = table or all_sites()
    issue = seed if seed in ISSUE_MODULES else max(ISSUE_MODULES)
    weight = {mod: len(s) * (ISSUE_WEIGHT[issue]
                             if mod in ISSUE_MODULES[issue] else 1.0)
              for mod, s in table.items()}
    total = sum(weight.values())
    quota = {mod: n * w / total for mod, w in weight.items()}
    count = {mod: int(q) for mod, q in quota.items()}
    rest = sorted(quota, key=lambda mod: (count[mod] - quota[mod], mod))
    for mod in rest[:n - sum(count.values())]:
        count[mod] += 1
    rng = random.Random(seed)
    drawn = []
    for mod in sorted(table):
        order = rng.sample(table[mod], len(table[mod]))
        drawn.extend(itertools.islice(filter(valid, order), count[mod]))
    rng.shuffle(drawn)
    return drawn


def _status(code, tail):
    return ("survived" if code in (0, 5) and "passed" in tail
            else "caught" if code == 1 else "timeout" if code is None
            else "error")


def run_one(site, tree, env, timeout, also=()):
    """Run one mutant on its module's test files (and the files `also`).

    In two pytest runs: first the files written for the survivors and
    the module's own ``test_<stem>.py``, then, if the mutant survived
    them, the others (in the time left). One run would not do: the test
    order of ``conftest.py`` puts the long groups first, so with ``-x``
    a slow file would run before the targeted one that kills the mutant.
    """
    relpath = site["file"][len("mrac_control/"):]
    path = tree / site["file"]
    original = path.read_text()
    planted = original[:site["start"]] + site["new"] + original[site["end"]:]
    tests = tests_for(relpath)
    # the files of an earlier run, unless renamed or removed since
    tests += [t for t in also if t not in tests and (ROOT / t).is_file()]
    own = "test_" + pathlib.Path(relpath).stem.lstrip("_")
    first = [t for t in tests
             if t in _ADDED or pathlib.Path(t).stem == own]
    phases = [first, [t for t in tests if t not in first]] if first else [tests]
    # no test files: pytest would collect the whole suite
    seconds, status, tail = 0.0, "survived", "no test files"
    for files in filter(None, phases):
        code, tail, spent = run_planted(path, planted, tree, env, files,
                                        timeout - seconds,
                                        options=("-m", "not slow"))
        seconds = round(seconds + spent, 1)
        status = _status(code, tail)
        if status != "survived" or seconds >= timeout:
            break
    keep = ("id", "file", "line", "operator", "change", "source")
    return {**{k: site[k] for k in keep}, "tests": tests, "status": status,
            "seconds": seconds, "summary": tail}


def load():
    path = RESULTS_FILE[0]
    return json.loads(path.read_text()) if path.exists() else {}


def save(results):
    RESULTS_FILE[0].write_text(json.dumps(results, indent=1, sort_keys=True) + "\n")


#: Survivors left, and why no test was added (mutant id: why).
LEFT = {
    "sim/_watch.py:245:44:binop":
        "after a solver failure the probes for a non-finite derivative "
        "reach 1e-9..1 output intervals past the last step; the mutant "
        "probes 1e-9/span..1/span. It names another signal only if the "
        "derivative is finite within one interval and not beyond, a "
        "failure no small system was found to produce",
    "twr/studies/sample_time.py:230:4:delete":
        "the study's plot legend; sample_time.py is being rewritten for "
        "issue 20 item 3 by another helper, so no test was added here",
    "engine/specialise.py:88:4:delete":
        "specialised modules are built for numba only; their tests are "
        "slow-marked (a compile each), so the 'not slow' subset the "
        "mutants run never calls specialise()",
    "engine/codegen.py:312:39:compare":
        "LoopCode.structure feeds only the numba specialisation (see "
        "specialise.py above): exercised by slow-marked tests only",
    "cli/uncertainty.py:89:16:compare":
        "the command's default horizon (30 s) is read only when the whole "
        "study runs (minutes); no fast test runs that command",
    "sim/diagram.py:428:49:binop":
        "drawing only: where a loop-back edge meets a box's top or bottom "
        "(the tests check the outputs' ports and straight labels)",
    "sim/diagram.py:493:38:binop":
        "drawing only: an elbow edge's label below instead of above it",
    "examples/benchmarks.py:219:55:constant":
        "l1_benchmark's solver atol 1e-8 -> 1.05e-8: undocumented, and the "
        "results move far below any stated accuracy of the benchmark",
    # seed 30 (issue 30)
    "twr/studies/_frozen.py:175:8:delete":
        "the reference inputs r of the frozen loop's operating point: "
        "every registered controller with r inputs uses r linearly (u = "
        "-K1 x + K2 r with K held and left out, x_m' = Am x_m + Bm r), so "
        "the Jacobian does not depend on r: the radius at r = 0 and at "
        "the scenario's r agree to 1e-11 (the linearisation's round-off) "
        "for mrac, mrac_feedforward, mrac_integral, mrac_matched, "
        "mrac_matched_bias and mrac_saturation (three states, scales 0.3 "
        "to 30). Only a controller nonlinear in r would show it; none is "
        "registered, so no test",
}


def _kind(status):
    return {"caught": "killed", "error": "killed"}.get(status, status)


def report(results):
    """Print the score before and after by module.

    killed: caught (or an error: the mutant broke the import); a
    timeout is neither killed nor survived and is counted apart; the
    equivalent mutants (`EQUIVALENT`) are left out of the score.
    """
    by = collections.defaultdict(lambda: [collections.Counter(),
                                          collections.Counter()])
    for r in results.values():
        mod = r["file"][len("mrac_control/"):]
        for k, status in enumerate((r.get("before", r["status"]),
                                    r["status"])):
            kind = _kind(status)
            # an equivalent mutant cannot be killed, whether its tests
            # passed or ran out of time
            if kind in ("survived", "timeout") and r["id"] in EQUIVALENT:
                kind = "equivalent"
            by[mod][k][kind] += 1
    head = (f"{'module':34s} {'n':>3s} | {'kill':>4s} {'t/o':>3s} {'surv':>4s} "
            f"{'score':>6s} | {'kill':>4s} {'t/o':>3s} {'surv':>4s} {'eq':>3s} "
            f"{'score':>6s}")
    print(f"{'':38s} | {'before':^20s} | {'after':^24s}")
    print(head)
    total = [collections.Counter(), collections.Counter()]
    for mod in sorted(by):
        for k in (0, 1):
            total[k].update(by[mod][k])
        print(_row(mod, *by[mod]))
    print(_row("total", *total))
    for r in sorted(results.values(), key=lambda r: r["id"]):
        if r["status"] in ("survived", "timeout"):
            why = EQUIVALENT.get(r["id"]) or LEFT.get(r["id"], "")
            tag = "equivalent" if r["id"] in EQUIVALENT else r["status"]
            print(f"  {tag:10s} {r['id']}  {r['change']}: {r['source'][:50]}"
                  + (f"\n             {why}" if why else ""))


def _score(c):
    scored = c["killed"] + c["survived"] + c["timeout"]
    return f"{100 * c['killed'] / scored:5.1f}%" if scored else "    - "


def _row(name, before, after):
    n = sum(before.values())
    return (f"{name:34s} {n:3d} | {before['killed']:4d} {before['timeout']:3d} "
            f"{before['survived'] + before['equivalent']:4d} {_score(before):>6s}"
            f" | {after['killed']:4d} {after['timeout']:3d} "
            f"{after['survived']:4d} {after['equivalent']:3d} "
            f"{_score(after):>6s}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=160)
    parser.add_argument("--seed", type=int, default=20)
    parser.add_argument("--part", default="1/1", help="k/m: the k-th of m slices")
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("--limit", type=int, default=None,
                        help="stop after this many mutants run")
    parser.add_argument("--rerun", choices=("survived", "open", "all"),
                        help="re-run the results file's survivors, its "
                             "survivors and timeouts ('open'), or all")
    parser.add_argument("--only", nargs="+", metavar="ID")
    parser.add_argument("--before", action="store_true",
                        help="leave out the test files that main does not "
                             "have (the score before the new tests)")
    parser.add_argument("--list-sites", action="store_true")
    parser.add_argument("--list", action="store_true",
                        help="print the sample and its test files, no run")
    parser.add_argument("--report", action="store_true")
    parser.add_argument("--results", type=pathlib.Path, default=RESULTS,
                        help="the results file (default %(default)s)")
    args = parser.parse_args(argv)
    RESULTS_FILE[0] = args.results
    if args.before:
        NEW_TESTS.update(new_test_files())
    results = load()
    if args.report:
        report(results)
        return 0
    table = all_sites()
    if args.list_sites:
        for mod, s in table.items():
            print(f"{len(s):5d} {mod:40s} {' '.join(tests_for(mod))}")
        print(f"{sum(map(len, table.values())):5d} sites")
        return 0
    by_id = {s["id"]: s for ss in table.values() for s in ss}
    if args.rerun or args.only:
        wanted = {"survived": ("survived",), "open": ("survived", "timeout")}
        ids = args.only or [i for i, r in results.items()
                            if args.rerun == "all"
                            or r["status"] in wanted[args.rerun]]
        missing = [i for i in ids if i not in by_id]
        if missing:
            sys.exit("mutants no longer found (the code moved): "
                     + ", ".join(missing))
        bad = [i for i in ids if not valid(by_id[i])]
        if bad:
            sys.exit("mutants no longer valid: " + ", ".join(bad))
        todo = [by_id[i] for i in ids]
    else:
        k, m = map(int, args.part.split("/"))
        drawn = sample(args.sample, args.seed, table)
        todo = [s for i, s in enumerate(drawn) if i % m == k - 1
                and s["id"] not in results]
    if args.list:
        for s in todo:
            print(f"{s['id']:50s} {s['change']:24s} {s['source'][:60]}")
        return 0
    if args.limit is not None:
        todo = todo[:args.limit]
    with tempfile.TemporaryDirectory(prefix="mrac-random-mutants-") as tmp:
        tree = pathlib.Path(tmp)
        scratch_copy(tree)
        cache = os.environ.get("MRAC_CONTROL_MUTATION_CACHE")
        if cache is None:
            # a copy of the compiled-code cache, so the unchanged kernels
            # are not compiled again (and mutants cannot touch the real one)
            cache = str(tree / ".cache")
            warm = pathlib.Path.home() / ".cache" / "mrac_control"
            if warm.is_dir():
                shutil.copytree(warm, cache, ignore=shutil.ignore_patterns(
                    "__pycache__"))
        env = dict(os.environ, PYTHONPATH=str(tree), MRAC_CONTROL_CACHE=cache)
        for n, site in enumerate(todo, 1):
            previous = results.get(site["id"])
            # a re-run keeps the files the first run used
            r = run_one(site, tree, env, args.timeout,
                        previous["tests"] if previous else ())
            r["seed"] = previous.get("seed") if previous else args.seed
            if previous and previous["status"] != r["status"]:
                r["before"] = previous.get("before", previous["status"])
            elif previous and "before" in previous:
                r["before"] = previous["before"]
            results[site["id"]] = r
            save(results)
            print(f"[{n}/{len(todo)}] {r['status']:8s} {r['seconds']:6.1f} s "
                  f"{site['id']}  {site['change']}", flush=True)
    report(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
