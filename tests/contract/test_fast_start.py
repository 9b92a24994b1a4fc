"""A fast first contact: the import, the CLI's help and its errors.

``import mrac_control`` loads none of python-control, numba, pandas or
matplotlib (each public name is imported on its first use), the CLI
parses its arguments before it imports the simulation, and numba is
imported only to compile -- the equations decorated before it still
reach compiled code. The budgets are generous (the targets, 0.5 s for
the import and 1 s for ``--help``, are measured in docs/guide/speed.md):
a loaded machine does not fail them.
"""

import io
import json
import os
import pathlib
import subprocess
import sys
import types

import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.engine.codegen import compiling

ROOT = pathlib.Path(mc.__file__).resolve().parents[1]
#: Modules a first contact must not pay for.
HEAVY = ("numba", "pandas", "matplotlib", "control", "scipy",
         "mrac_control.engine")
#: Seconds: several times the targets (0.5 s import, 1 s CLI).
IMPORT_BUDGET, CLI_BUDGET = 5.0, 10.0


def run_python(code, env=None, timeout=CLI_BUDGET):
    """Run `code` in a fresh interpreter from the repository's root."""
    return subprocess.run([sys.executable, "-c", code], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, **(env or {})})


def loaded_after(code):
    """Which of `HEAVY` a fresh interpreter holds after running `code`."""
    # What is loaded, not how fast: a loaded machine must not fail it.
    done = run_python(code + "\nimport sys, json\nprint(json.dumps("
                      f"[m for m in {HEAVY!r} if m in sys.modules]))",
                      timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


def test_the_import_loads_nothing_heavy():
    assert loaded_after("import mrac_control") == []


def test_the_import_is_within_its_budget():
    done = run_python("import time\nstart = time.perf_counter()\n"
                      "import mrac_control\n"
                      "print(time.perf_counter() - start)")
    assert done.returncode == 0, done.stderr
    assert float(done.stdout) < IMPORT_BUDGET


def test_a_block_and_the_robot_do_not_load_numba_pandas_or_the_engine():
    loaded = loaded_after(
        "import numpy as np\nimport mrac_control as mc\n"
        "from mrac_control import twr\n"
        "mc.adaptive_law(np.eye(2), np.eye(2))\ntwr.paper_scenario()")
    assert not {"numba", "pandas", "mrac_control.engine"} & set(loaded)


@pytest.mark.parametrize("argv, code, out", [
    (["--help"], 0, "stdout"),
    (["paper", "--help"], 0, "stdout"),
    (["paper", "--bogus"], 2, "stderr"),
    (["paper", "--horizon", "-1"], 2, "stderr"),
    (["sweep", "--n", "0"], 2, "stderr"),
    (["sweep", "--help"], 0, "stdout"),
    (["compare", "--help"], 0, "stdout"),
    (["compare", "--scenario", "bogus"], 2, "stderr"),
    (["compare", "--controller", "bogus"], 2, "stderr"),
    (["compare", "--robot", "bogus"], 2, "stderr"),
    (["bullet", "--help"], 0, "stdout"),
    (["bullet", "--inner", "bogus"], 2, "stderr"),
    (["bullet", "--trajectory", "bogus"], 2, "stderr"),
    (["bullet", "--horizon", "0"], 2, "stderr"),
    (["bogus"], 2, "stderr"),
])
def test_the_cli_answers_help_and_bad_arguments_without_the_simulation(
        argv, code, out):
    done = run_python(
        "import sys\nfrom mrac_control.cli import main\n"
        f"try:\n    main({argv!r})\nexcept SystemExit as exc:\n"
        "    print('exit', exc.code)\n"
        f"print('loaded', [m for m in {HEAVY!r} if m in sys.modules])")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[-1] == "loaded []"
    assert lines[-2] == f"exit {code}"
    assert "mrac-twr" in getattr(done, out)


def test_every_public_name_is_listed_and_resolves():
    assert set(mc._LAZY) == set(mc.__all__)
    assert set(mc.__all__) | set(mc._SUBPACKAGES) <= set(dir(mc))
    assert set(twr.SUBNAMESPACES) <= set(dir(twr))
    assert mc.adaptive_law.__module__ == "mrac_control.blocks.law"
    assert twr.batch.simulate_batch.__module__ == \
        "mrac_control.twr.batch.simulate"
    assert isinstance(mc.twr, types.ModuleType)
    assert mc.__version__
    with pytest.raises(AttributeError, match="has no attribute 'bogus'"):
        mc.bogus
    with pytest.raises(AttributeError, match="has no attribute 'bogus'"):
        twr.bogus


def test_the_cli_parser_lists_every_subcommand():
    from mrac_control.cli import build_parser

    help_text = build_parser(()).format_help()
    for name in ("paper", "compare", "sweep", "bullet"):
        assert name in help_text
    with pytest.raises(ValueError, match=r"^commands: unknown subcommand"):
        build_parser(["bogus"])


def test_numba_imported_later_still_compiles_the_equations():
    """An equation decorated before numba is imported reaches compiled code.

    A user's own compiled function that calls the package's equations is
    compiled with `mrac_control.kernel.jit.njit`, which registers them
    first (there is no import hook on numba).
    """
    done = run_python("""
import sys
import numpy as np
from mrac_control.twr.models.posture import (POSTURE_ERROR_LAYOUT,
                                             posture_error_output)
assert "numba" not in sys.modules
from mrac_control.kernel.jit import njit

@njit
def compiled(u, theta):
    y = np.zeros(3)
    posture_error_output(0.0, np.zeros(0), u, theta, y)
    return y

u, theta = np.array([0.1, 0.2, 0.3, 1.0, -0.5, 1.2]), POSTURE_ERROR_LAYOUT.pack()
y = np.zeros(3)
posture_error_output(0.0, np.zeros(0), u, theta, y)
print(np.array_equal(compiled(u, theta), y))
""", timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split()[-1] == "True"


class _Dispatcher:
    """Stands for a numba function: its signatures and its cache index."""

    def __init__(self, signatures, index):
        self.signatures = signatures
        self._cache = types.SimpleNamespace(
            _cache_file=types.SimpleNamespace(_index_path=str(index)))


@pytest.mark.parametrize("signatures, on_disk, says", [
    ([], False, True),           # first call on this machine: compiles
    ([], True, False),           # in numba's disk cache
    (["(float64,)"], False, False),  # compiled in this process already
])
def test_compiling_speaks_only_when_a_call_compiles(tmp_path, signatures,
                                                    on_disk, says):
    index = tmp_path / "mrac_loop_x.integrate_serial-1.py311.nbi"
    if on_disk:
        index.write_text("")
    module = types.SimpleNamespace(
        integrate_serial=_Dispatcher(signatures, index))
    stream = io.StringIO()
    with compiling(module, "integrate_serial", "twr_loop", stream=stream):
        pass
    lines = stream.getvalue().splitlines()
    if says:
        assert len(lines) == 2
        assert "compiling the loop 'twr_loop' (integrate_serial)" in lines[0]
        assert "once per machine" in lines[0]
        assert lines[1].startswith("mrac_control: compiled the loop "
                                   "'twr_loop' (integrate_serial) in ")
    else:
        assert lines == []


def test_compiling_is_silent_for_the_python_module():
    module = types.SimpleNamespace(rhs=lambda *args: None)
    stream = io.StringIO()
    with compiling(module, "rhs", "loop", stream=stream):
        pass
    assert stream.getvalue() == ""


@pytest.mark.slow
def test_a_cold_compile_says_so_once_per_machine(tmp_path):
    """From empty caches the compiled engine announces its compile once."""
    code = """
import numpy as np
import control as ct
import mrac_control as mc
plant = ct.ss([[0, 1], [0, -1]], [[0], [16]], np.eye(2), 0)
ref = mc.reference_model([[0, 1], [-4, -4]], [[0], [4]])
law, clsys = mc.create_mrac_iosystem(plant, ref, state_signals=['y[0]', 'y[1]'],
                                     input_signals=['u[0]'])
mc.simulate(clsys, np.linspace(0, 1, 11), 1.0, engine='compiled')
"""
    env = {"MRAC_CONTROL_CACHE": str(tmp_path / "mc"),
           "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    first = run_python(code, env, timeout=600)
    assert first.returncode == 0, first.stderr
    assert "mrac_control: compiling the loop" in first.stderr
    assert "once per machine" in first.stderr
    again = run_python(code, env, timeout=600)
    assert again.returncode == 0, again.stderr
    assert "compiling" not in again.stderr
