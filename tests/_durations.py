"""The scheduling groups of the suite and their measured times.

pytest-xdist (``--dist loadgroup``) hands whole groups to its workers:
a group is a test file, except the notebooks, each its own group, so two
workers can run two of them. `conftest.py` starts the longest groups
first (longest-processing-time order), so no long group starts last and
runs alone. The times are in ``durations.txt``; regenerate them after a
change that moves the suite's time::

    python -m pytest --durations=0 -p no:cacheprovider > /tmp/log.txt
    python tests/_durations.py < /tmp/log.txt > tests/durations.txt
"""

import pathlib
import re
import sys

#: Files whose tests are independent of each other and long: each test
#: is a group.
SPLIT_FILES = ("test_notebooks.py",)
TIMES = pathlib.Path(__file__).with_name("durations.txt")
_LINE = re.compile(r"^\s*([\d.]+)s (?:call|setup|teardown)\s+(\S+)")


def group_of(nodeid):
    """The group of the test `nodeid` (its file, or itself in `SPLIT_FILES`)."""
    path = nodeid.split("::", 1)[0]
    return nodeid if path.rsplit("/", 1)[-1] in SPLIT_FILES else path


def measured_times():
    """Seconds per group, from ``durations.txt`` (empty if it is missing)."""
    if not TIMES.exists():
        return {}
    times = {}
    for line in TIMES.read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            seconds, group = line.split(None, 1)
            times[group] = float(seconds)
    return times


def main(lines):
    """Print each group's total time, longest first, from `--durations` output."""
    totals = {}
    for line in lines:
        match = _LINE.match(line)
        if match:
            group = group_of(match[2])
            totals[group] = totals.get(group, 0.0) + float(match[1])
    print("# seconds per scheduling group (see tests/_durations.py)")
    for group, seconds in sorted(totals.items(), key=lambda kv: -kv[1]):
        print(f"{seconds:.1f} {group}")


if __name__ == "__main__":
    main(sys.stdin)
