"""Sphinx configuration of the mrac_control documentation.

Build (offline, warnings as errors)::

    python -m sphinx -W -b html docs docs/_build/html

The math is typeset by MathJax 3 served from the site itself
(``_static/mathjax``, copied from the ``sphinx-mathjax-offline`` package
of the docs extra), so the pages render without a network.

The notebooks live in ``notebooks/`` (the tests execute them there); they
are copied into ``docs/notebooks/`` at build time and rendered with their
stored outputs, never executed here.
"""

import inspect
import pathlib
import shutil
import sys

DOCS = pathlib.Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))

import mrac_control  # noqa: E402

project = "mrac_control"
author = "the mrac_control developers"
copyright = "the mrac_control developers"
release = version = mrac_control.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    # MathJax 3 from the package, not a CDN: sets mathjax_path to
    # _static/mathjax/tex-chtml.js and copies the files into the build
    "sphinx-mathjax-offline",
    "numpydoc",
    "myst_nb",
]

# No intersphinx: the build must not need the network.
exclude_patterns = ["_build", "_generated", "**.ipynb_checkpoints",
                    "jupyter_execute"]
templates_path = ["_templates"]
default_role = "py:obj"      # `name` in a docstring links when it resolves

autosummary_generate = True
autodoc_default_options = {"members": False}
autodoc_typehints = "none"     # the docstrings give the types
# the Bullet pages build with the docs extra alone (pybullet is the bullet extra's)
autodoc_mock_imports = ["pybullet", "pybullet_data"]
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False

myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3
nb_execution_mode = "off"    # stored outputs only: tests/contract/test_notebooks.py runs them
nb_merge_streams = True

html_theme = "pydata_sphinx_theme"
html_title = "mrac_control"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
}
html_static_path = []


def _copy_notebooks():
    """Copy ``notebooks/*.ipynb`` into the docs source (not committed)."""
    target = DOCS / "notebooks"
    target.mkdir(exist_ok=True)
    sources = sorted((ROOT / "notebooks").glob("*.ipynb"))
    names = {path.name for path in sources}
    for stale in target.glob("*.ipynb"):
        if stale.name not in names:
            stale.unlink()
    for path in sources:
        copy = target / path.name
        if not copy.exists() or copy.read_bytes() != path.read_bytes():
            shutil.copyfile(path, copy)


_copy_notebooks()
# autosummary writes a stub per name here; start afresh so that a name
# taken out of the reference leaves no stale page behind
shutil.rmtree(DOCS / "api" / "generated", ignore_errors=True)


def _write_cli_help():
    """Write ``mrac-twr --help`` and each subcommand's help as markdown."""
    import argparse
    import os

    from mrac_control.cli import build_parser

    columns = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "88"         # argparse wraps to this width
    parser = build_parser()
    subparsers = next(action for action in parser._actions
                      if isinstance(action, argparse._SubParsersAction))
    parts = ["```text", parser.format_help().rstrip(), "```"]
    for name, sub in subparsers.choices.items():
        parts += ["", f"## `mrac-twr {name}`", "", "```text",
                  sub.format_help().rstrip(), "```"]
    if columns is None:
        del os.environ["COLUMNS"]
    else:
        os.environ["COLUMNS"] = columns
    target = DOCS / "_generated"
    target.mkdir(exist_ok=True)
    text = "\n".join(parts) + "\n"
    path = target / "cli_help.md"
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


_write_cli_help()


def _defining_docs(name, obj):
    """Return the ``#:`` comment of a re-exported constant where it is set."""
    from sphinx.pycode import ModuleAnalyzer
    for modname, module in sorted(sys.modules.items()):
        if not modname.startswith("mrac_control") or module is None:
            continue
        if getattr(module, name, None) is not obj or modname.count(".") < 1:
            continue
        try:
            docs = ModuleAnalyzer.for_module(modname).find_attr_docs()
        except Exception:            # a module without source
            continue
        if ("", name) in docs:
            return list(docs[("", name)]), modname
    return None, None


def _document_constants(app, what, name, obj, options, lines):
    """Give a constant re-exported by a package the comment of its module."""
    if what != "data":
        return
    type_doc = inspect.getdoc(type(obj)) or ""
    if lines and "\n".join(lines).strip() != type_doc.strip():
        return                       # the constant has its own docs
    lines.clear()
    short = name.rsplit(".", 1)[-1]
    found, modname = _defining_docs(short, obj)
    if found:
        lines.extend(found)
        lines.extend(["", f"Defined in ``{modname}``."])


def setup(app):
    # before numpydoc (priority 500) formats the docstring
    app.connect("autodoc-process-docstring", _document_constants, priority=400)
