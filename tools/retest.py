"""Move the test files into one folder per package, contracts apart.

Run from anywhere inside the repository::

    python tools/retest.py            # move with git mv
    python tools/retest.py --check    # list what would move

Rerunnable: a test file still at ``tests/`` is moved to its folder of
`FOLDERS`; a file of no folder is reported (add it to the table).
References ``tests/test_name.py`` in the repository's text files follow
the file (``tests/folder/test_name.py``). Test
node ids in ``tests/slow_tests.txt`` are file names, so they stay valid;
the helper modules (``tests/_*.py``) stay at ``tests/`` and
``tests/conftest.py`` puts that folder on ``sys.path``.
"""

import argparse
import pathlib
import re
import subprocess
import sys

#: Folder -> the test files it holds (without ``.py``).
FOLDERS = {
    "contract": [
        "test_docstrings", "test_keywords", "test_layers", "test_bad_input",
        "test_value_checks", "test_validation", "test_docs", "test_readme",
        "test_public_surface", "test_unused_options", "test_safe_defaults",
        "test_fuzz", "test_memory_budget", "test_notebooks",
        "test_mutation_survivors", "test_headline_numbers", "test_figures",
        "test_peers", "test_fast_start"],
    "kernel": ["test_layout", "test_kernel_params_cache"],
    "blocks": [
        "test_adaptive_law", "test_shl", "test_features",
        "test_modifications", "test_concurrent", "test_indirect", "test_l1",
        "test_mit_rule", "test_discrete", "test_state_feedback"],
    "design": ["test_matching", "test_refmodel", "test_refmodel_analysis",
               "test_lyapunov_features"],
    "sim": ["test_simulation_service", "test_divergence", "test_diagram",
            "test_sampled", "test_long_horizon", "test_response_data"],
    "engine": ["test_fast_agreement", "test_fast_early_stage",
               "test_fast_independent", "test_checkpoint"],
    "twr": [
        "test_robot", "test_twr_digital", "test_twr_loop", "test_twr_models",
        "test_trajectories", "test_scenarios", "test_wrapped_headings",
        "test_stepping_contract", "test_velocity_mrac", "test_dynamic_robot",
        "test_limits_and_inner_loop", "test_antiwindup", "test_baselines",
        "test_adaptation_controllers", "test_realistic_tracking",
        "test_noise", "test_robot_schedule", "test_bullet",
        "test_bullet_study", "test_fast_batch", "test_fast_family",
        "test_fast_sweep", "test_uncertainty_study",
        "test_sample_time_study", "test_metrics", "test_comparison",
        "test_controller_registry"],
    "examples": ["test_rohrs", "test_wing_rock"],
    "cli": ["test_analysis_and_cli", "test_cli_compare"],
}


#: Text files whose references to test files are rewritten.
TEXT_SUFFIXES = {".py", ".md", ".rst", ".ipynb", ".toml", ".txt", ".cfg",
                 ".json", ".yml", ".yaml"}


def _rewrite_references(root, where):
    pattern = re.compile(r"tests/(test_\w+)\.py")

    def moved(match):
        folder = where.get(match.group(1))
        return (f"tests/{folder}/{match.group(1)}.py" if folder
                else match.group(0))

    files = subprocess.run(["git", "ls-files"], capture_output=True,
                           text=True, check=True, cwd=root).stdout.split()
    for name in files:
        path = root / name
        if path.suffix not in TEXT_SUFFIXES or not path.is_file() \
                or name.startswith("tools/retest"):
            continue
        text = path.read_text(errors="surrogateescape")
        new = pattern.sub(moved, text)
        if new != text:
            path.write_text(new, errors="surrogateescape")
            print(f"references rewritten: {name}")


def _one_level_deeper(path):
    """Paths a moved test builds from its own location gain a level."""
    text = path.read_text()
    new = (text.replace("Path(__file__).resolve().parents[1]",
                        "Path(__file__).resolve().parents[2]")
           .replace("Path(__file__).parent.parent",
                    "Path(__file__).parent.parent.parent"))
    if new != text:
        path.write_text(new)
        print(f"paths one level deeper: {path.name}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="list the moves, change nothing")
    args = parser.parse_args(argv)
    root = pathlib.Path(subprocess.run(
        ["git", "rev-parse", "--show-toplevel"], capture_output=True,
        text=True, check=True).stdout.strip())
    tests = root / "tests"
    where = {name: folder for folder, names in FOLDERS.items()
             for name in names}
    unplaced = []
    for path in sorted(tests.glob("test_*.py")):
        folder = where.get(path.stem)
        if folder is None:
            unplaced.append(path.name)
            continue
        target = tests / folder / path.name
        print(f"{path.relative_to(root)} -> {target.relative_to(root)}")
        if not args.check:
            target.parent.mkdir(exist_ok=True)
            subprocess.run(["git", "mv", str(path), str(target)], check=True,
                           cwd=root)
            _one_level_deeper(target)
    if not args.check:
        _rewrite_references(root, where)
    if unplaced:
        print("no folder for: " + ", ".join(unplaced), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
