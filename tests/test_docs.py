"""The docs hold together: every relative link of README.md and docs/
names a file that exists (and a heading that exists, for #anchors), and
docs/ is split into reference pages and dated notes, all listed in
docs/README.md."""

import re

import pytest

from conftest import ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def _anchor(heading: str) -> str:
    """GitHub's anchor of a heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def _anchors(page) -> set:
    return {_anchor(line.lstrip("#")) for line in page.read_text().splitlines()
            if line.startswith("#")}


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(page):
    text = re.sub(r"```.*?```", "", page.read_text(), flags=re.S)
    broken = []
    for target in LINK.findall(text):
        if re.match(r"[a-z]+:", target):
            continue  # https:, mailto:
        path, _, anchor = target.partition("#")
        where = (page.parent / path).resolve() if path else page
        if not where.exists():
            broken.append(target)
        elif anchor and where.suffix == ".md" and anchor not in _anchors(
                where):
            broken.append(target)
    assert not broken, f"{page.name}: {broken}"


def test_notes_are_dated_and_listed():
    notes = sorted((ROOT / "docs" / "notes").glob("*"))
    assert notes
    index = (ROOT / "docs" / "README.md").read_text()
    for note in notes:
        if note.is_dir():
            # A note's scripts and tables live in a folder of its name.
            assert note.with_suffix(".md").is_file(), note.name
            continue
        assert re.fullmatch(r"\d{4}-\d{2}-\d{2}-[a-z0-9-]+\.md", note.name), (
            note.name)
        assert f"(notes/{note.name})" in index, note.name
    for page in (ROOT / "docs").glob("*.md"):
        if page.name != "README.md":
            assert f"({page.name})" in index, page.name
