"""The Python examples of README.md run and print what their comments say,
its links resolve, and the CI script runs its test command.

The README's other headline numbers are checked in
tests/contract/test_headline_numbers.py.
"""

import contextlib
import io
import pathlib
import re

import numpy as np
from control import TimeResponseData

from _headline import assert_as_written

ROOT = pathlib.Path(__file__).parent.parent.parent


def test_readme_python_examples_run():
    # The examples of the user guide run in tests/contract/test_docs.py.
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks
    tracked = 0
    for block in blocks:
        namespace, printed = {}, io.StringIO()
        with contextlib.redirect_stdout(printed):
            exec(compile(block, "README.md", "exec"), namespace)
        assert_prints_as_commented(block, printed.getvalue())
        for value in namespace.values():
            if isinstance(value, TimeResponseData) and "x_e" in value.output_labels:
                # Every tracking response of the README ends with A on B's path.
                err = np.hypot(value.outputs["x_e"][-1], value.outputs["y_e"][-1])
                assert err < 0.05
                tracked += 1
    assert tracked >= 2


def assert_prints_as_commented(block, output):
    """Each ``print(...)  # <number> ...`` line printed that number."""
    comments = re.findall(r"^print\(.*#\s*([-+0-9.e]+)", block, re.M)
    values = output.split()
    assert len(values) == len(comments)
    for written, value in zip(comments, values):
        assert_as_written(written, float(value))


def test_readme_links_resolve():
    text = (ROOT / "README.md").read_text()
    targets = re.findall(r"\]\(([^)#]+)\)", text)
    local = [t for t in targets if "://" not in t]
    assert any(t.startswith("docs/guide/") for t in local)
    missing = [t for t in local if not (ROOT / t).exists()]
    assert not missing


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    commands = re.findall(r"```bash\n(.*?)```", readme, re.S)
    test_command = next(c.strip() for c in commands if "pytest" in c)
    assert '".[test,docs]"' in test_command      # so the docs build is not skipped
    assert test_command in (ROOT / ".ci" / "run").read_text()
