"""Sphinx configuration of the auvtrack documentation (``make docs``).

The user guide is the README and docs/*.md (MyST Markdown), the API reference is generated from
the docstrings of the installed package (``make docs`` installs it first), the C++ reference is
Doxygen's HTML of cpp/include (Debian's doxygen), copied in as ``cpp/``, and the examples page
shows each script of examples/ with what it prints and the figures it draws, run at build time
into docs/_generated/. Nothing is fetched from the network: no intersphinx, no CDN.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import auvtrack

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"

project = "auvtrack"
author = "the auvtrack authors"
copyright = "the auvtrack authors, BSD-3-Clause"
release = version = str(auvtrack.__version__)

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "_generated", "cpp_mainpage.md", "api/generate.py"]
myst_heading_anchors = 3
myst_enable_extensions = ["colon_fence"]
# Links of the README to the repository's own files (bench/RESULTS.md, tests/...) are not pages
# of this site: they stay plain links.
myst_all_links_external = False
# Type names that two modules export (auvtrack.Vehicle subclasses the core's, the thruster
# classes are re-exported) resolve to either page: not a defect of the text.
suppress_warnings = ["myst.xref_missing", "ref.python"]

autosummary_generate = True  # one page per public name, in docs/api/generated (not committed)
autosummary_imported_members = True
autodoc_default_options = {"members": True, "show-inheritance": False}
autodoc_member_order = "bysource"
autoclass_content = "both"  # the constructor's parameters (the gains) on the class's page
autodoc_typehints = "description"
autodoc_typehints_description_target = "documented_params"
autodoc_typehints_format = "short"
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_rtype = False

# One page per class with its members described in place (no method tables: their one-line
# summaries lose the escaping of |x|, and pybind11's __init__ docstrings list the overloads).
templates_path = ["_templates"]

html_theme = "alabaster"
html_title = f"auvtrack {release}"
html_static_path: list[str] = []
html_extra_path = [str(GENERATED / "doxygen")]  # the C++ reference, as cpp/index.html
html_theme_options = {
    "description": "Singularity-free trajectory tracking for underwater vehicles",
    "fixed_sidebar": True,
    "page_width": "1180px",
    "sidebar_width": "240px",
}

#: The examples run at build time (the firmware one needs a C++ build and is only shown).
RUN_EXAMPLES = ["helix_in_10_lines", "custom_vehicle", "montecarlo_study", "plot_result"]


def _run_examples() -> None:
    for name in RUN_EXAMPLES:
        out = GENERATED / "examples" / name
        script = ROOT / "examples" / f"{name}.py"
        stamp = out / "output.txt"
        if stamp.exists() and stamp.stat().st_mtime >= script.stat().st_mtime:
            continue
        shutil.rmtree(out, ignore_errors=True)
        out.mkdir(parents=True)
        proc = subprocess.run(
            [sys.executable, str(script), "."], cwd=out, capture_output=True, text=True
        )
        if proc.returncode != 0:
            raise RuntimeError(f"examples/{name}.py failed:\n{proc.stderr}")
        stamp.write_text(proc.stdout)


def _doxygen() -> None:
    exe = shutil.which("doxygen")
    if exe is None:
        raise RuntimeError("the C++ reference needs doxygen (Debian: apt-get install doxygen)")
    out = GENERATED / "doxygen"
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, AUVTRACK_DOXYGEN_OUT=str(out), AUVTRACK_VERSION=release)
    subprocess.run(
        [exe, str(DOCS / "Doxyfile")], cwd=ROOT, env=env, check=True, stdout=subprocess.DEVNULL
    )


_BAR = re.compile(r"(?<!\\)\|")
_SECTION_REMARK = re.compile(r"^(\s*)(Parameters|Returns|Raises|Attributes) \((.*)\)\s*$")


def _escape_bars(
    app: object, what: str, name: str, obj: object, options: object, lines: list[str]
) -> None:
    """The docstrings write norms as ``|p - p_d|``, which reST reads as a substitution: escape
    every bar that does not start a table row."""
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        table_row = stripped.startswith("+") or (
            stripped.startswith("|") and stripped.endswith("|") and stripped.count("|") >= 3
        )
        if "|" in line and not table_row:
            lines[i] = _BAR.sub(r"\\|", line)
        # pybind11's signatures, e.g. ``__init__(self, *args, **kwargs)`` or ``(k1, *, leakage)``:
        # reST reads a bare * as the start of emphasis.
        lines[i] = (
            lines[i]
            .replace("**kwargs", r"\*\*kwargs")
            .replace("*args", r"\*args")
            .replace(", *,", r", \*,")  # a keyword-only marker
        )


def _section_remarks(
    app: object, what: str, name: str, obj: object, options: object, lines: list[str]
) -> None:
    """A heading such as "Parameters (the paper's values are the defaults)" over its rule:
    numpydoc (napoleon, which runs after this) wants the bare section name, so the remark goes
    above it."""
    for i in range(len(lines) - 1):
        m = _SECTION_REMARK.match(lines[i])
        if m and set(lines[i + 1].strip()) == {"-"}:
            lines[i : i + 2] = [f"{m[1]}*{m[3]}*", "", f"{m[1]}{m[2]}", f"{m[1]}{'-' * len(m[2])}"]


def _skip_tuple_fields(
    app: object, what: str, name: str, obj: object, skip: bool, options: object
) -> bool | None:
    """NamedTuple fields are described by the class's Attributes section already."""
    if (getattr(obj, "__doc__", None) or "").startswith("Alias for field number"):
        return True
    return None


def _readme() -> None:
    """docs/readme.md: the README, its links to docs/*.md and bench/RESULTS.md made links to
    this site's pages (written at each build, not committed)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    text = text.replace("](docs/", "](").replace("](bench/RESULTS.md)", "](benchmarks.md)")
    header = "<!-- written by docs/conf.py from README.md at each build: edit README.md -->\n"
    target = DOCS / "readme.md"
    if not target.exists() or target.read_text(encoding="utf-8") != header + text:
        target.write_text(header + text, encoding="utf-8")


def _prepare(app: object, config: object) -> None:
    _readme()
    _run_examples()
    _doxygen()


def setup(app: object) -> None:
    # before html_extra_path is checked
    app.connect("config-inited", _prepare)  # type: ignore[attr-defined]
    app.connect("autodoc-process-docstring", _section_remarks, priority=100)  # type: ignore[attr-defined]
    app.connect("autodoc-process-docstring", _escape_bars)  # type: ignore[attr-defined]
    app.connect("autodoc-skip-member", _skip_tuple_fields)  # type: ignore[attr-defined]
