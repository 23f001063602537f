"""The README's first hour, as written: ``make run``, then the block under
"The first hour", in a copy of the clone; and the headless notebook
command's executable after the set-up the README names."""

import importlib.metadata
import os
import re
import shlex
import shutil
import subprocess
import sys
import tomllib

import pytest

from conftest import ROOT

# make run in a copy of the clone, and the README blocks.
pytestmark = pytest.mark.slow

README = ROOT / "README.md"


def _section(heading: str) -> str:
    """The README's text from ``heading`` to the next heading of its level."""
    text = README.read_text()
    level = heading.split(" ")[0]
    start = text.index(f"\n{heading}\n")
    end = text.find(f"\n{level} ", start + len(heading) + 2)
    return text[start:end if end >= 0 else len(text)]


def _blocks(section: str) -> list[str]:
    return re.findall(r"^```sh\n(.*?)^```$", section, re.S | re.M)


def _recipe(target: str) -> list[str]:
    """The command lines of a Makefile rule, as make would run them."""
    lines = (ROOT / "Makefile").read_text().splitlines()
    start = next(i for i, line in enumerate(lines)
                 if re.match(rf"{re.escape(target)}\s*:", line))
    recipe = []
    for line in lines[start + 1:]:
        if not line.startswith("\t"):
            break
        recipe.append(line[1:])
    return recipe


def _copy_of_the_clone(tmp_path):
    """The clone's files (tracked and new, not ignored) in ``tmp_path``, with
    ``.venv`` standing for the venv that runs the tests, installed and up to
    date for make (its stamp newer than pyproject.toml)."""
    names = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT,
        check=True, capture_output=True, text=True).stdout.split("\0")
    clone = tmp_path / "clone"
    for name in filter(None, names):
        source = ROOT / name
        if source.is_file():
            (clone / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, clone / name)
    venv = clone / ".venv"
    venv.mkdir()
    (venv / "bin").symlink_to(os.path.join(sys.prefix, "bin"))
    (venv / ".installed").touch()
    env = dict(os.environ, PYTHONPATH=str(clone), MPLBACKEND="Agg")
    env.pop("VIRTUAL_ENV", None)
    # make must see the set-up as done: else it would pip install into the
    # venv running these tests.
    up_to_date = subprocess.run(["make", "-q", ".venv/.installed"], cwd=clone,
                                env=env)
    assert up_to_date.returncode == 0, "make would reinstall the venv"
    return clone, env


def _bash(script: str, cwd, env) -> subprocess.CompletedProcess:
    # errexit: the block fails if any one of its commands fails.
    return subprocess.run(["bash", "-e", "-o", "pipefail", "-c", script],
                          cwd=cwd, env=env, capture_output=True, text=True)


@pytest.mark.skipif(sys.prefix == sys.base_prefix,
                    reason="the block activates .venv: run in a venv "
                    "(make test makes one)")
def test_the_first_hour_block_runs_as_written_after_make_run(tmp_path):
    block, = _blocks(_section("## The first hour"))[:1]
    assert "drake-adaptive" in block
    clone, env = _copy_of_the_clone(tmp_path)
    run = subprocess.run(["make", "run"], cwd=clone, env=env,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    assert (clone / "out" / "fig8_u_shapes.png").is_file()
    done = _bash(block, clone, env)
    assert done.returncode == 0, (
        f"the first-hour block failed:\n{done.stdout}\n{done.stderr}")
    # The figures the block names are there, and the block's simulate ran.
    assert (clone / "s2.png").stat().st_size > 10_000
    assert "fig10_mixed_shapes" in done.stdout


def test_make_run_is_what_the_readme_says():
    # The test above runs make's recipe; it must be the simulate with
    # figures in out/ that the README's first hour follows.
    assert any("drake-adaptive simulate --plot-dir out" in line
               for line in _recipe("run"))


def _requirements(distribution: str, extras=()) -> set[str]:
    """The names of the distributions that installing ``distribution`` with
    ``extras`` brings, itself included (from the installed metadata)."""
    def norm(name):
        return re.sub(r"[-_.]+", "-", name).lower()
    seen, todo = set(), [(distribution, tuple(extras))]
    while todo:
        name, wanted = todo.pop()
        if norm(name) in seen and not wanted:
            continue
        seen.add(norm(name))
        try:
            requires = importlib.metadata.requires(name) or []
        except importlib.metadata.PackageNotFoundError:
            continue
        for requirement in requires:
            spec, _, marker = requirement.partition(";")
            extra = re.search(r"extra\s*==\s*['\"]([^'\"]+)", marker)
            if extra and extra.group(1) not in wanted:
                continue
            base = re.match(r"[A-Za-z0-9_.\-]+", spec.strip()).group(0)
            inner = re.search(r"\[([^\]]+)\]", spec)
            more = tuple(inner.group(1).split(",")) if inner else ()
            if norm(base) not in seen or more:
                todo.append((base, more))
    return seen


def _owner_of_script(script: str) -> str:
    for dist in importlib.metadata.distributions():
        if any(ep.group == "console_scripts" and ep.name == script
               for ep in dist.entry_points):
            return re.sub(r"[-_.]+", "-", dist.metadata["Name"]).lower()
    pytest.fail(f"no installed distribution provides {script}")


def test_the_headless_notebook_command_works_after_make_run():
    notebook = _section("## The first hour")
    block = next(b for b in _blocks(notebook) if "nbconvert" in b)
    # Joined continuation lines, comments dropped: the command as typed.
    command = next(line for line in block.replace("\\\n", " ").splitlines()
                   if "--execute" in line)
    words = shlex.split(command, comments=True)
    assert words[0] == ".venv/bin/jupyter" and words[1] == "nbconvert"
    assert "after `make run` or `make test`" in block
    # The extras the set-up of make run and make test installs...
    install = next(line for line in _recipe("$(STAMP)") if " -e " in line)
    extras = re.search(r"\.\[([^\]]+)\]", install).group(1).split(",")
    assert "run: $(STAMP)" in (ROOT / "Makefile").read_text()
    assert "test: $(STAMP)" in (ROOT / "Makefile").read_text()
    # ... bring the program that `jupyter nbconvert` runs (this clone's
    # pyproject.toml, then the installed metadata of what it names),
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    direct = list(project["dependencies"])
    for extra in extras:
        direct += project["optional-dependencies"][extra]
    brought = set()
    for requirement in direct:
        name = re.match(r"[A-Za-z0-9_.\-]+", requirement).group(0)
        inner = re.search(r"\[([^\]]+)\]", requirement)
        brought |= _requirements(name, inner.group(1).split(",") if inner
                                 else ())
    assert _owner_of_script("jupyter-nbconvert") in brought
    assert _owner_of_script("jupyter") in brought
    # and here, where they are installed, it answers.
    bin_dir = os.path.join(sys.prefix, "bin")
    answer = subprocess.run(
        [os.path.join(bin_dir, "jupyter"), "nbconvert", "--version"],
        env=dict(os.environ, PATH=bin_dir + os.pathsep + os.environ["PATH"]),
        capture_output=True, text=True)
    assert answer.returncode == 0, answer.stderr


def test_compare_help_lists_its_suites(capsys):
    from drake_adaptive.benchmarks.compare import SUITES
    from drake_adaptive.cli import main
    assert main(["compare", "-h"]) == 0
    suites = capsys.readouterr().out.split("\n  --suites SUITES", 1)[1]
    suites = " ".join(suites.split("\n  --", 1)[0].split())
    for suite in SUITES:
        assert f"{suite} (" in suites, suites
