"""numpydoc validation of every public docstring.

The public names are collected, not listed: the ``__all__`` of
`mrac_control` and of each public subpackage (`twr` and its
subnamespaces, `examples`, `cli`, and any added later), the names that
left it for their defining module (`_public.MOVED`), and the public methods and
properties those classes define. Each goes through
`numpydoc.validate.validate`, and every check fails the test except the
ones in `IGNORED`:

- GL01-GL10: layout (summary right after the quotes, closing quotes on
  their own line, no double blank lines, known sections in numpydoc's
  order, ``::`` after directives), and GL08: a docstring exists;
- SS01-SS06: a one-line summary that starts with a capital letter, ends
  with a period and, for functions, starts with an infinitive verb;
- PR01-PR10: Parameters match the signature (PR01 none undocumented,
  PR02 none unknown, PR03 in order), each with a type and a sentence;
  dataclass fields are the class's parameters;
- RT01-RT05: a function that returns something has a Returns section,
  each value with a type and a sentence;
- YD01 (Yields for generators) and SA02-SA04 (a See Also entry, when
  there is one, has a capitalised description with a period).

Constants (`DEFAULT_*`, tables such as `CONTROLLERS`) have no docstring
of their own; `test_constants_are_documented` asks for the ``#:``
comment Sphinx reads instead.
"""

import inspect
import pathlib
import re

import pytest

from _public import moved_objects, public_packages

numpydoc_validate = pytest.importorskip("numpydoc.validate")

import mrac_control  # noqa: E402

#: numpydoc checks not enforced, each with why.
IGNORED = {
    # ES01: short functions need no extended summary.
    "ES01": "No extended summary found",
    # EX01: examples live in the notebooks and the docs' user guide; a
    # docstring example is welcome, not required.
    "EX01": "No examples section found",
    # SA01: a See Also section is optional.
    "SA01": "See Also section not found",
}


def _is_member(value):
    return (inspect.isfunction(value) or isinstance(value, property)
            or isinstance(value, (classmethod, staticmethod)))


def public_objects():
    """Qualified names of the public functions, classes and members.

    The packages' ``__all__``, then the names that left it for their
    defining module (`_public.MOVED`), by that module's name.
    """
    exported = [(f"{package.__name__}.{name}", getattr(package, name))
                for package in public_packages() for name in package.__all__]
    names, seen = [], set()
    for qualified, obj in [*exported, *moved_objects().items()]:
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue                  # constants: see the test below
        if id(obj) in seen:
            continue
        seen.add(id(obj))
        names.append(qualified)
        if inspect.isclass(obj):
            names += [f"{qualified}.{attr}"
                      for attr, value in vars(obj).items()
                      if not attr.startswith("_") and _is_member(value)]
    return names


def public_constants():
    """(package, name) of the public names that are plain values."""
    return [(package, name) for package in public_packages()
            for name in package.__all__
            if not callable(getattr(package, name))
            and not inspect.ismodule(getattr(package, name))]


PUBLIC = public_objects()


def test_collection_finds_the_public_api():
    # A floor, not a count: the collection must see the subpackages and
    # the methods, so that a bug in it cannot pass an empty list.
    assert len(PUBLIC) > 200
    assert "mrac_control.twr.simulate" in PUBLIC
    assert "mrac_control.twr.batch.BatchResponse.metrics" in PUBLIC
    assert "mrac_control.twr.Trajectory.position" in PUBLIC


@pytest.mark.parametrize("name", PUBLIC,
                         ids=[n[len("mrac_control."):] or n for n in PUBLIC])
def test_docstring_is_valid(name):
    result = numpydoc_validate.validate(name)
    errors = [f"{code}: {message}" for code, message in result["errors"]
              if code not in IGNORED]
    assert errors == [], f"{name} ({result['file']}:{result['file_line']})"


def _assignments(name):
    """(file, commented) for each module-level ``name = ...``.

    The sources are read, not imported (a code template of the fast
    paths is not importable on its own).
    """
    found = []
    for path in sorted(pathlib.Path(mrac_control.__file__).parent.rglob(
            "*.py")):
        source = path.read_text(encoding="utf-8")
        for match in re.finditer(rf"^(.*)\n{re.escape(name)}\s*(?::.*)?=",
                                 source, flags=re.MULTILINE):
            found.append((path.name, match.group(1).startswith("#:")))
    return found


@pytest.mark.parametrize("package, name", public_constants(),
                         ids=[f"{p.__name__}.{n}"
                              for p, n in public_constants()])
def test_constants_are_documented(package, name):
    found = _assignments(name)
    assert found, f"{name}: no module-level assignment found"
    assert all(commented for _, commented in found), (
        f"{name}: add a '#:' comment line above its assignment in "
        f"{[module for module, commented in found if not commented]}")
