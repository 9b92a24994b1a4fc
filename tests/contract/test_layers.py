"""The package's layers and import graph (an import-linter contract).

Layer order: the private utilities at the top level (``core``:
``_validation``, ``_memory``) -> ``kernel`` (block equations) ->
``blocks`` and ``design`` (the generic MRAC blocks and their design
tools) -> ``sim`` and ``engine`` (simulation service, generated code) ->
the robot application ``twr`` (beside ``examples``) -> ``cli``. Inside
``twr`` the sub-layers are ``twr.models`` (robots) -> ``twr.control``
(controllers) -> ``twr`` (its own modules: loop, scenarios, simulate,
...) -> ``twr.metrics`` and ``twr.physics`` (physics-engine robots; the
Husky's ``twr.bullet`` is its face) -> ``twr.plots`` and ``twr.batch`` ->
``twr.sweeps`` and ``twr.studies``, then ``twr.face`` (``twr``'s
``__init__``, which re-exports the names of the lower sub-layers and
imports the subnamespaces). A module imports only from its own folder,
the layers before it and the folders of its own layer listed in
`SIBLINGS` (``blocks`` and ``design`` use each other; ``engine`` uses
``sim``'s guards and ``sim``'s service runs ``engine``; ``examples``
never use ``twr``); the import graph has no cycle. ``mrac_control``
itself (its ``__init__``, the package's face) re-exports the public
names of the generic layers: it sits above them and below ``twr``.
"""

import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2] / "mrac_control"
ORDER = {"core": 0, "kernel": 1, "blocks": 2, "design": 2, "sim": 3,
         "engine": 3, "face": 4, "examples": 5, "twr.models": 5,
         "twr.control": 6, "twr": 7, "twr.metrics": 8, "twr.physics": 8,
         "twr.plots": 9,
         "twr.batch": 9, "twr.sweeps": 10, "twr.studies": 10,
         "twr.face": 11, "cli": 12}
#: Folders of the robot application with a sub-layer of their own.
TWR_FOLDERS = ("models", "control", "metrics", "physics", "plots", "batch",
               "sweeps", "studies")
#: Folders of the same layer that a folder may import from.
SIBLINGS = {"blocks": {"design"}, "design": {"blocks"}, "engine": {"sim"},
            "sim": {"engine"}}


def layer(module):
    if module == "mrac_control.__main__":     # ``python -m mrac_control``
        return "cli"
    if module == "mrac_control":              # the re-exports
        return "face"
    if module == "mrac_control.twr":          # twr's re-exports
        return "twr.face"
    if module == "mrac_control.twr.bullet":   # the Husky over the physics
        return "twr.physics"
    parts = module.split(".")
    if len(parts) > 2 and parts[1] == "twr" and parts[2] in TWR_FOLDERS:
        return f"twr.{parts[2]}"
    return parts[1] if len(parts) > 1 and parts[1] in ORDER else "core"


def module_name(path):
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports(path):
    """Every mrac_control module `path` imports, anywhere in the file."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module
                                          else []))
            else:
                target = node.module or ""
            if target.startswith("mrac_control"):
                found.add(target)
                for alias in node.names:  # "from . import module"
                    sub = f"{target}.{alias.name}"
                    if (ROOT.parent / (sub.replace(".", "/") + ".py")).exists():
                        found.add(sub)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names
                         if a.name.startswith("mrac_control"))
    found.discard(name)
    return found


MODULES = {module_name(p): p for p in ROOT.rglob("*.py")}


@pytest.mark.parametrize("name", sorted(MODULES))
def test_module_imports_only_earlier_layers(name):
    mine = layer(name)
    for target in imports(MODULES[name]):
        theirs = layer(target)
        ok = (ORDER[theirs] < ORDER[mine] or theirs == mine
              or theirs in SIBLINGS.get(mine, ()))
        assert ok, f"{name} ({mine}) imports {target} ({theirs})"


def test_import_graph_has_no_cycle():
    graph = {name: {t for t in imports(path) if t in MODULES}
             for name, path in MODULES.items()}
    # a package's __init__ re-exports its modules: not a dependency back
    state = {}

    def visit(node, stack):
        state[node] = "open"
        for nxt in graph[node]:
            if nxt == node.rsplit(".", 1)[0] or nxt.startswith(node + "."):
                continue
            if state.get(nxt) == "open":
                cycle = stack[stack.index(nxt):] + [nxt]
                if not any(part in MODULES and MODULES[part].name ==
                           "__init__.py" for part in cycle):
                    raise AssertionError(f"import cycle: {' -> '.join(cycle)}")
            elif nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = "done"

    for name in sorted(graph):
        if name not in state:
            visit(name, [name])


PLANTED = [
    # a kernel equation that runs a simulation: the lowest layer reaching up
    ("kernel", "from ..sim.guards import guarded_response\n",
     "imports mrac_control.sim.guards"),
    # the generic engine reaching into the robot application
    ("engine", "from ..twr.scenario import Scenario\n",
     "imports mrac_control.twr.scenario"),
    # a core utility importing the robot
    (None, "from .twr import simulate\n", "imports mrac_control.twr"),
    # a robot model reaching up to a controller
    ("twr/models", "from ..control.baselines import lqr_law\n",
     "imports mrac_control.twr.control.baselines"),
    # a controller that runs the loop's simulation
    ("twr/control", "from ..simulate import simulate\n",
     "imports mrac_control.twr.simulate"),
    # the loop's modules importing a study, or twr's own face
    ("twr", "from .studies.uncertainty import uncertainty_study\n",
     "imports mrac_control.twr.studies.uncertainty"),
    ("twr/batch", "from .. import paper_scenario\n",
     "imports mrac_control.twr "),
]


@pytest.mark.parametrize("folder, source, message", PLANTED,
                         ids=["kernel-imports-sim", "engine-imports-twr",
                              "core-imports-twr", "model-imports-control",
                              "control-imports-simulate",
                              "loop-imports-study", "batch-imports-twr-face"])
def test_a_planted_violation_is_caught(folder, source, message):
    """The check itself can fail."""
    bad = (ROOT / folder if folder else ROOT) / "_planted_layer_violation.py"
    bad.write_text(source)
    name = module_name(bad)
    MODULES[name] = bad
    try:
        with pytest.raises(AssertionError, match=message):
            test_module_imports_only_earlier_layers(name)
    finally:
        del MODULES[name]
        bad.unlink()


def test_every_folder_has_a_layer():
    folders = {path.parent.name for path in ROOT.glob("*/__init__.py")}
    folders |= {f"twr.{path.parent.name}"
                for path in ROOT.glob("twr/*/__init__.py")}
    assert folders == set(ORDER) - {"core", "face", "twr.face"}
