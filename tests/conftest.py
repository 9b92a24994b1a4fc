"""Shared fixtures, the markers of the fast subset, and the test order.

A seeded generator and matplotlib without a screen; the markers
``slow``, ``numba``, ``notebooks`` and ``docs`` (``python -m pytest -m
"not slow"`` runs the fast subset). The longest groups run first: each
test gets its scheduling group (`_durations.group_of`: its file, or
itself for a notebook) as an ``xdist_group`` mark, and pytest-xdist
(``--dist loadgroup --no-loadscope-reorder``) hands out the groups in
collection order, so a long group collected last would run alone at the
end while the other workers wait.
"""

import pathlib

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from _durations import group_of, measured_times  # noqa: E402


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
#: Measured seconds per scheduling group (``durations.txt``).
GROUP_TIMES = measured_times()
#: Files whose every test is of one kind.
FILE_MARKS = {"test_notebooks.py": ("notebooks", "slow"),
              "test_docs.py": ("docs", "slow")}
#: Files that compile generated code with numba (on first use per machine).
NUMBA_FILES = {"test_fast_agreement.py", "test_fast_batch.py",
               "test_fast_family.py", "test_fast_sweep.py",
               "test_fast_independent.py", "test_velocity_mrac.py",
               "test_uncertainty_study.py", "test_checkpoint.py",
               "test_engines.py"}


def _longest_first(item):
    """Sort key of a test: its group's measured time, longest first."""
    return -GROUP_TIMES.get(group_of(item.nodeid), 0.0)


def pytest_collection_modifyitems(config, items):
    """Mark tests slow, numba, notebooks or docs; long groups first."""
    items.sort(key=_longest_first)     # stable: a group stays in order
    for item in items:
        item.add_marker(pytest.mark.xdist_group(group_of(item.nodeid)))
        name = item.path.name
        node = f"{name}::{item.name}"
        for mark in FILE_MARKS.get(name, ()):
            item.add_marker(mark)
        if node in SLOW:
            item.add_marker("slow")
        if name in NUMBA_FILES or "numba" in item.name \
                or "compiled" in item.name:
            item.add_marker("numba")
