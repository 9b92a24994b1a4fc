"""Shared fixtures, the markers of the fast subset, and the test order.

A seeded generator and matplotlib without a screen; the markers
``slow``, ``numba``, ``notebooks`` and ``docs`` (``python -m pytest -m
"not slow"`` runs the fast subset). The longest files run first
(`FIRST_FILES`, then the files with the most slow tests): pytest-xdist
(``--dist loadfile``) hands out files in collection order, so a long
file collected last would run alone at the end while the other workers
wait.
"""

import pathlib

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture
def rng():
    """A seeded random generator, so failures reproduce."""
    return np.random.default_rng(20261212)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt
    plt.close("all")


_HERE = pathlib.Path(__file__).parent
#: Measured slow tests (see the file's header).
SLOW = {line.strip() for line in (_HERE / "slow_tests.txt").read_text(
    ).splitlines() if line.strip() and not line.startswith("#")}
#: Files whose every test is of one kind.
FILE_MARKS = {"test_notebooks.py": ("notebooks", "slow"),
              "test_docs.py": ("docs", "slow")}
#: Files that start first, longest first: each is one worker's task
#: under ``--dist loadfile`` (the notebooks, the docs build).
FIRST_FILES = ("test_notebooks.py", "test_docs.py")
#: Files that compile generated code with numba (on first use per machine).
NUMBA_FILES = {"test_fast_agreement.py", "test_fast_batch.py",
               "test_fast_family.py", "test_fast_sweep.py",
               "test_fast_independent.py", "test_velocity_mrac.py",
               "test_uncertainty_study.py", "test_checkpoint.py"}


def _file_order(items):
    """Sort key of a test's file: `FIRST_FILES`, then most slow tests."""
    slow = {}
    for node in SLOW:
        name = node.split("::", 1)[0]
        slow[name] = slow.get(name, 0) + 1

    def key(item):
        name = item.path.name
        if name in FIRST_FILES:
            return (FIRST_FILES.index(name), 0)
        return (len(FIRST_FILES), -slow.get(name, 0))
    return key


def pytest_collection_modifyitems(config, items):
    """Mark tests slow, numba, notebooks or docs; long files first."""
    items.sort(key=_file_order(items))     # stable: a file stays in order
    for item in items:
        name = item.path.name
        node = f"{name}::{item.name}"
        for mark in FILE_MARKS.get(name, ()):
            item.add_marker(mark)
        if node in SLOW:
            item.add_marker("slow")
        if name in NUMBA_FILES or "numba" in item.name \
                or "compiled" in item.name:
            item.add_marker("numba")
