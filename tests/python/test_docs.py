"""The documentation's sources: the API pages list every public name (docs/api/generate.py
writes them; a stale page fails here), and every page of docs/ is in the site's table of
contents. `make docs` builds the site with warnings as errors."""

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"

spec = importlib.util.spec_from_file_location("generate_api", DOCS / "api" / "generate.py")
generate = importlib.util.module_from_spec(spec)
spec.loader.exec_module(generate)


@pytest.mark.parametrize("name, text", sorted(generate.pages().items()))
def test_api_pages_are_current(name, text):
    assert (DOCS / "api" / name).read_text() == text, "run python docs/api/generate.py"


def test_every_public_module_has_a_page():
    import pkgutil

    import auvtrack

    documented = {m for m, _ in generate.MODULES}
    public = {
        f"auvtrack.{m.name}"
        for m in pkgutil.iter_modules(auvtrack.__path__)
        if not m.name.startswith("_")
    }
    assert public <= documented, public - documented
    assert generate.public_names("auvtrack.animate") == sorted(
        importlib.import_module("auvtrack.animate").__all__
    )


def test_every_guide_page_is_in_the_table_of_contents():
    index = (DOCS / "index.md").read_text()
    entries = set(re.findall(r"^([\w/-]+)$", index, flags=re.M))
    pages = {p.stem for p in DOCS.glob("*.md")} - {"index", "cpp_mainpage", "readme"}
    assert pages <= entries, pages - entries
    assert {"readme", "examples", "api/index"} <= entries
