"""The documentation site: complete API reference, running examples, clean build.

The reference must list every name of every public ``__all__``; the
Python examples of the guide pages must run; and ``python -m sphinx -W``
must build the site with no warning, with a page for every public name and
the notebooks rendered with their stored figures.
"""

import importlib
import importlib.util
import pathlib
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from _public import PUBLIC_MODULES, public_packages as _packages
from mrac_control.twr.control import registry

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
DOCS_EXTRA = ("sphinx", "numpydoc", "myst_nb", "pydata_sphinx_theme",
              "sphinx-mathjax-offline")
CHROMIUM = pathlib.Path("/usr/bin/chromium")


def public_packages():
    """``mrac_control``, its subpackages not named ``_...``, the modules
    with a page of their own (the Bullet ones need the ``bullet`` extra,
    which the test extra has)."""
    return [package.__name__ for package in _packages()] + list(PUBLIC_MODULES)


def public_names():
    names = set()
    for package in public_packages():
        module = importlib.import_module(package)
        assert hasattr(module, "__all__"), f"{package} has no __all__"
        names.update(f"{package}.{name}" for name in module.__all__)
    return names


def reference_entries():
    """Full names listed in the autosummary tables of ``docs/api/*.rst``."""
    entries = set()
    for path in sorted((DOCS / "api").glob("*.rst")):
        module = None
        in_table = False
        for line in path.read_text().splitlines():
            if line.startswith(".. currentmodule::"):
                module = line.split("::")[1].strip()
            elif line.startswith(".. autosummary::"):
                in_table = True
            elif in_table and line.strip() and not line.startswith(" "):
                in_table = False
            elif in_table and line.strip() and not line.strip().startswith(":"):
                entries.add(f"{module}.{line.strip().lstrip('~')}")
    return entries


def test_public_packages_are_the_documented_ones():
    # A new public subpackage needs its place in the API reference.
    assert public_packages() == [
        "mrac_control", "mrac_control.blocks", "mrac_control.cli",
        "mrac_control.design", "mrac_control.engine", "mrac_control.examples",
        "mrac_control.kernel", "mrac_control.sim", "mrac_control.twr",
        "mrac_control.twr.batch", "mrac_control.twr.control",
        "mrac_control.twr.metrics", "mrac_control.twr.models",
        "mrac_control.twr.physics", "mrac_control.twr.plots", "mrac_control.twr.studies",
        "mrac_control.twr.sweeps", *PUBLIC_MODULES]
    pages = {path.stem for path in (DOCS / "api").glob("*.rst")}
    assert pages == {"index", "core", "twr", "metrics", "batch", "studies",
                     "examples", "cli", "kernel", "bullet", "layers"}
    documented = {line.split("::")[1].strip()
                  for path in (DOCS / "api").glob("*.rst")
                  for line in path.read_text().splitlines()
                  if line.startswith(".. automodule::")}
    assert set(public_packages()) <= documented


def test_every_public_name_is_in_the_reference():
    names, entries = public_names(), reference_entries()
    assert len(names) > 150
    assert not names - entries, f"not in docs/api: {sorted(names - entries)}"
    assert not entries - names, f"not public: {sorted(entries - names)}"


def test_nothing_cites_the_internal_design_notes():
    # The reading of the paper is docs/paper_reading.md, part of the project.
    generated = (DOCS / "_build", DOCS / "_generated", DOCS / "notebooks",
                 DOCS / "api" / "generated")
    files = [*ROOT.joinpath("mrac_control").rglob("*.py"),
             *ROOT.joinpath("benchmarks").rglob("*.py"),
             *ROOT.joinpath("notebooks").glob("*.ipynb"),
             *DOCS.rglob("*.md"), *DOCS.rglob("*.rst"), *DOCS.rglob("*.py"),
             ROOT / "README.md"]
    files = [path for path in files
             if not any(path.is_relative_to(folder) for folder in generated)]
    citing = [str(path.relative_to(ROOT)) for path in files
              if "DESIGN" + ".md" in path.read_text()]
    assert len(files) > 100
    assert not citing


#: Documentation pages with Python examples (the guide; moved from README).
EXAMPLE_PAGES = [page for page in sorted(DOCS.rglob("*.md"))
                 if "```python" in page.read_text()
                 and not page.is_relative_to(DOCS / "_build")]


def test_the_guide_pages_carry_the_examples():
    assert DOCS / "guide" / "loop.md" in EXAMPLE_PAGES
    assert len(EXAMPLE_PAGES) >= 8


@pytest.mark.parametrize("page", EXAMPLE_PAGES, ids=[p.stem for p in EXAMPLE_PAGES])
def test_docs_python_examples_run(page):
    blocks = re.findall(r"```python\n(.*?)```", page.read_text(), re.S)
    registered = dict(registry._FACTORIES)   # an example may add a controller
    try:
        for block in blocks:
            _run_example(block, page)
    finally:
        registry._FACTORIES.clear()
        registry._FACTORIES.update(registered)
    if page.stem == "loop":
        assert any("resp = ct.input_output_response(loop" in b for b in blocks)


def _run_example(block, page):
    namespace = {}
    exec(compile(block, str(page.relative_to(ROOT)), "exec"), namespace)
    resp = namespace.get("resp")
    if resp is not None:
        # The block-by-block loop (guide/loop.md): A ends on B's circle.
        err = np.hypot(resp.outputs["x_e"][-1], resp.outputs["y_e"][-1])
        assert err < 0.05


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    missing = [name for name in DOCS_EXTRA if importlib.util.find_spec(name) is None]
    if missing:
        pytest.skip(f"the docs extra is not installed (no {', '.join(missing)}): "
                    f"pip install '.[docs]'")
    out = tmp_path_factory.mktemp("html")
    build = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "-q", "-b", "html",
         "-d", str(out / ".doctrees"), str(DOCS), str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stderr[-5000:]
    assert "WARNING" not in build.stderr, build.stderr[-5000:]
    return out


def test_docs_build_with_a_page_for_every_public_name(site):
    pages = {path.stem for path in (site / "api" / "generated").glob("*.html")}
    missing = sorted(public_names() - pages)
    assert not missing, f"no reference page: {missing}"
    page = (site / "api" / "generated" / "mrac_control.adaptive_law.html").read_text()
    assert "Parameters" in page and "math" in page


def test_docs_render_the_notebooks_with_their_figures(site):
    for notebook in sorted((ROOT / "notebooks").glob("*.ipynb")):
        stored = notebook.read_text().count('"image/png"')
        html = (site / "notebooks" / f"{notebook.stem}.html").read_text()
        assert html.count("<img ") == stored, notebook.name
        assert "cell_output" in html, notebook.name


def test_docs_guide_links_into_the_reference(site):
    for page in [*sorted((site / "guide").glob("*.html")), site / "index.html"]:
        html = page.read_text()
        # A role that did not resolve is rendered as code without a link.
        unresolved = re.findall(r'(?<!">)<code class="xref py[^"]*">'
                                r'<span class="pre">([^<]+)</span>', html)
        assert not unresolved, (page.name, unresolved)
        for image in re.findall(r'<img [^>]*src="([^"]+)"', html):
            assert (page.parent / image).is_file(), (page.name, image)


@pytest.mark.skipif(not CHROMIUM.exists(), reason="no /usr/bin/chromium "
                    "(.ci/run installs Debian's chromium)")
def test_docs_math_is_typeset_without_a_network(site):
    # MathJax comes with the site (_static/mathjax), not from a CDN: a
    # headless browser with every connection refused (a proxy on a closed
    # port) still typesets the math, MathJax 3's mjx-container elements
    page = site / "api" / "generated" / "mrac_control.adaptive_law.html"
    html = page.read_text()
    scripts = re.findall(r'<script[^>]*src="([^"]*mathjax[^"]*)"', html)
    assert scripts and not any("//" in src for src in scripts), scripts
    assert (page.parent / scripts[0]).is_file()
    profile = site.parent / "chromium-profile"
    shutil.rmtree(profile, ignore_errors=True)
    dom = subprocess.run(
        [str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu",
         "--proxy-server=127.0.0.1:9", "--proxy-bypass-list=<-loopback>",
         f"--user-data-dir={profile}", "--virtual-time-budget=20000",
         "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=180).stdout
    typeset = dom.count("<mjx-container")
    # one per displayed or inline formula of the page (17 today: the
    # law, the Lyapunov functions, the modifications)
    assert typeset == html.count('class="math') >= 10
