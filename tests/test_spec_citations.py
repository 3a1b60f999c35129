"""Citations of the project's specification (``docs/spec``) point at pages and headings that exist.

A citation is ``docs/spec/<page>.md §<name>``; the page must have a Markdown heading whose
text begins with ``§<name>`` (docs/spec/README.md, "Citing this specification"). The external
SPHysics reference the code used to cite is gone from the repository: its citations were
repointed by ``.ci/repoint_spec_citations.sh``, which is the only file allowed to name it.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "docs" / "spec"
SCRIPT = ROOT / ".ci" / "repoint_spec_citations.sh"

CITATION = re.compile(r"docs/spec/([A-Za-z0-9_-]+\.md) §([A-Za-z0-9_-]+)")
HEADING = re.compile(r"^#{1,6} §([A-Za-z0-9_-]+)\b", re.MULTILINE)
SEARCHED = ("fortran", "pysph_driver", "tests", "docs", "validation", "benchmarks", "inputs", ".ci")
SUFFIXES = {".py", ".f90", ".md", ".txt", ".sh", ".toml", ".build", ".options"}
SKIPPED_DIRS = {"__pycache__", "build", "runs", ".venv"}


def text_files() -> list[Path]:
    """The repository's text files that may cite the specification (generated folders skipped)."""
    files = [ROOT / name for name in ("README.md", "CONTRIBUTING.md", "meson.build", "pyproject.toml")]
    for top in SEARCHED:
        for path in sorted((ROOT / top).rglob("*")):
            rel = path.relative_to(ROOT).parts
            if path.is_file() and path.suffix in SUFFIXES and not SKIPPED_DIRS.intersection(rel):
                files.append(path)
    return [f for f in files if f.is_file()]


def headings(page: Path) -> list[str]:
    """The ``§name`` of every citable heading of a specification page."""
    return HEADING.findall(page.read_text(encoding="utf-8"))


def broken_citations(text: str, spec: Path = SPEC) -> list[str]:
    """The citations in ``text`` whose page or heading does not exist under ``spec``."""
    known: dict[str, set[str]] = {}
    bad = []
    for page, name in CITATION.findall(text):
        if page not in known:
            path = spec / page
            known[page] = set(headings(path)) if path.is_file() else set()
        if name not in known[page]:
            bad.append(f"docs/spec/{page} §{name}")
    return bad


def test_the_checker_finds_a_missing_page_and_a_missing_heading(tmp_path: Path) -> None:
    (tmp_path / "a.md").write_text("# A\n\n## §here A heading\n\ntext\n### §deeper more\n")
    d = "docs/" + "spec/"  # built at run time, so that the repository-wide check skips these
    text = f"{d}a.md §here, {d}a.md §deeper, {d}a.md §gone, {d}b.md §here, {d}a.md §her"
    assert broken_citations(text, tmp_path) == [f"{d}a.md §gone", f"{d}b.md §here", f"{d}a.md §her"]


def test_every_citation_points_at_an_existing_heading() -> None:
    bad = []
    count = 0
    for path in text_files():
        text = path.read_text(encoding="utf-8", errors="replace")
        count += len(CITATION.findall(text))
        bad += [f"{path.relative_to(ROOT)}: {c}" for c in broken_citations(text)]
    assert not bad, "citations of missing pages or headings:\n" + "\n".join(bad)
    assert count > 100  # the code, tests and documents cite the specification throughout


@pytest.mark.parametrize("page", sorted(p.name for p in SPEC.glob("*.md")), ids=str)
def test_headings_are_unique_on_each_page(page: str) -> None:
    names = headings(SPEC / page)
    assert len(names) == len(set(names)), f"{page}: a § heading appears twice"


def test_every_page_is_in_the_index() -> None:
    index = (SPEC / "README.md").read_text(encoding="utf-8")
    missing = [p.name for p in SPEC.glob("*.md") if p.name != "README.md" and f"]({p.name})" not in index]
    assert not missing, f"docs/spec/README.md does not list {missing}"


def test_nothing_cites_the_external_reference() -> None:
    old = "sphysics_" + "reference"  # spelled in two parts so that this file does not match
    hits = [
        str(p.relative_to(ROOT))
        for p in text_files()
        if p != SCRIPT and old in p.read_text(encoding="utf-8", errors="replace")
    ]
    assert not hits, f"still citing the external reference (run .ci/repoint_spec_citations.sh): {hits}"
