"""Read a number from README.md and compare it with the package's value.

`written` finds the one sentence of the README that states a number (a
regular expression, ``#`` standing for each number) and returns the
numbers as written; `assert_as_written` checks a computed value to half
a unit of the last digit written. Used by tests/contract/test_headline_numbers.py
and by the tests that already compute a headline number
(tests/contract/test_readme.py, tests/examples/test_wing_rock.py, tests/blocks/test_concurrent.py),
so that no simulation runs twice.
"""

import functools
import pathlib
import re

ROOT = pathlib.Path(__file__).parent.parent
NUMBER = r"([0-9]+(?:\.[0-9]+)?(?:e-?[0-9]+)?)"


@functools.cache
def readme():
    """README.md with each paragraph on one line."""
    return re.sub(r"\s*\n\s*", " ", (ROOT / "README.md").read_text())


def written(pattern, text=None):
    """The numbers (as written) of the one match of `pattern`."""
    found = re.findall(pattern.replace("#", NUMBER), text or readme())
    assert len(found) == 1, f"README.md: {pattern!r} matched {len(found)} times"
    return found[0] if isinstance(found[0], tuple) else (found[0],)


def tolerance(number):
    """Half a unit of the last digit written: '17.76' -> 0.005."""
    mantissa, _, exponent = number.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** (int(exponent or 0) - decimals)


def assert_as_written(number, value):
    """`value` rounds to `number` (a string, as the README writes it)."""
    assert abs(value - float(number)) <= tolerance(number) * (1 + 1e-9), (
        f"README.md says {number}, the package gives {value:.6g}")
