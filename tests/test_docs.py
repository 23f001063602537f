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


MACHINE_PATH = re.compile(r"(?<![\w.$])/(?:work|root)/")
"""An absolute path of one machine (this project's /work/..., a root
home): a reader's machine has neither; the docs write $BARN_DIR."""


def test_no_doc_holds_one_machines_absolute_path():
    files = PAGES + sorted(p for p in (ROOT / "docs").rglob("*")
                           if p.suffix in (".py", ".sh"))
    found = [f"{p.relative_to(ROOT)}:{n}" for p in files
             for n, line in enumerate(p.read_text().splitlines(), 1)
             if MACHINE_PATH.search(line)]
    assert not found, found


DATED = re.compile(r"\b(\d{1,2} (Jan|Feb|Mar|Apr|May|Jun|Jul|Aug|Sep|Oct|"
                   r"Nov|Dec)\w* \d{4}|\d{4}-\d{2}-\d{2}|(Jan|Feb|Mar|Apr|"
                   r"May|Jun|Jul|Aug|Sep|Oct|Nov|Dec)\w* \d{1,2},? \d{4})")


def test_planners_reference_has_no_dated_headings():
    headings = [line for line in (ROOT / "docs" / "planners.md").read_text(
        ).splitlines() if line.startswith("#")]
    assert headings
    assert not [h for h in headings if DATED.search(h)], headings


def test_batches_column_list_is_the_tables():
    from drake_adaptive.loop.rows import BATCH_COLUMNS
    text = " ".join((ROOT / "docs" / "batches.md").read_text().split())
    names = [column[0] for column in BATCH_COLUMNS]
    after = names[names.index("outcome"):]
    assert f"then `{', '.join(after)}`" in text


def test_no_help_text_cites_an_issue():
    import contextlib
    import io
    from drake_adaptive.cli import build_parser, main
    commands = build_parser()._subparsers._group_actions[0].choices
    for command in ["", *commands]:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            main([command, "-h"] if command else ["-h"])
        assert not re.search(r"\bissue \d", out.getvalue()), command


def _code_lines(page):
    """The lines of ``page``'s code blocks (fenced, or indented four
    spaces after a blank line), continuation backslashes joined."""
    lines, fenced, previous_blank, indented = [], False, True, False
    for line in page.read_text().splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        indented = (line.startswith("    ") and (previous_blank or indented)
                    and not fenced)
        if fenced or indented:
            lines.append(line.strip())
        previous_blank = not line.strip()
    return "\n".join(lines).replace("\\\n", " ").splitlines()


def _documented_commands():
    found = []
    for page in PAGES:
        for line in _code_lines(page):
            command = re.sub(r"^(\.venv/bin/|\$ )", "", line).split(" #")[0]
            # A synopsis ([optional], A | B, ...) is not a command to run.
            if command.startswith("drake-adaptive ") and not re.search(
                    r"[\[\]|]|\.\.\.", command):
                found.append((page.relative_to(ROOT), command.strip()))
    return found


def test_every_documented_command_is_one_the_cli_takes():
    """Each ``drake-adaptive`` command in a code block of the docs names
    a subcommand and options that exist, with values they take (the
    BARN folder written $BARN_DIR, a placeholder): parsed, not run
    (tests/test_first_hour.py runs the README's first-hour block)."""
    import shlex
    from drake_adaptive.cli import build_parser
    commands = _documented_commands()
    assert len(commands) > 20
    wrong = []
    for page, command in commands:
        try:
            build_parser().parse_args(shlex.split(command)[1:])
        except SystemExit as e:
            if e.code:
                wrong.append(f"{page}: {command}")
    assert not wrong, wrong
