"""The tour notebook runs top to bottom, and is committed without outputs."""

import os
import shutil

import nbformat
import pytest

from conftest import ROOT

pytestmark = pytest.mark.slow  # runs the notebooks in a kernel

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))

QUIET_KERNEL = ["--IPKernelApp.log_level=ERROR"]
"""The kernel's arguments: its warning that it talks over TCP without
encryption (to this process, on this machine) is not news; the README's
headless command passes the same."""


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_committed_without_outputs(path):
    notebook = nbformat.read(path, as_version=4)
    for cell in notebook.cells:
        if cell.cell_type == "code":
            assert not cell.outputs and cell.execution_count is None, (
                f"{path.name}: clear the outputs before committing")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs(path, tmp_path, monkeypatch):
    from nbclient import NotebookClient
    # Short runs; deprecations are errors, as in `make test`.
    monkeypatch.setenv("DRAKE_ADAPTIVE_QUICK", "1")
    monkeypatch.setenv("DRAKE_DEPRECATION_RUNTIME_SEVERITY", "error")
    monkeypatch.setenv("DRAKE_ADAPTIVE_OUT", str(tmp_path))
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    notebook = nbformat.read(path, as_version=4)
    # Runs in a scratch folder, and writes its graph and replay there.
    client = NotebookClient(notebook, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}},
                            extra_arguments=QUIET_KERNEL)
    client.execute()  # raises CellExecutionError naming the failing cell
    assert (tmp_path / "fig9_replay.html").stat().st_size > 1_000_000
    printed = "".join(output.get("text", "") for cell in notebook.cells
                      if cell.cell_type == "code" for output in cell.outputs)
    # It teaches from what it ran: the ports read from the diagram, eq. (7)
    # on both sides, r_s for the four cases, the study's table.
    assert "planner    in: [('pose', 3), ('ranges', 8), ('goal', 2)]" in (
        printed)
    assert "wall on the right" in printed and "-> t_r = 0" in printed
    assert printed.count("-> r_s = ") == 4
    assert printed.count("fig9_cluttered_maze ") >= 3


def test_quick_flag_is_read_by_the_notebook():
    # The flag the test sets must be the one the notebook reads.
    text = (ROOT / "notebooks" / "tour.ipynb").read_text()
    assert 'os.environ.get(\\"DRAKE_ADAPTIVE_QUICK\\") == \\"1\\"' in text


def test_notebook_writes_to_the_clones_out_folder(tmp_path, monkeypatch):
    # Jupyter runs a notebook in its own folder; the README says its files
    # go to out/ at the clone's top, beside make run's figures.
    from nbclient import NotebookClient
    monkeypatch.delenv("DRAKE_ADAPTIVE_OUT", raising=False)
    clone = tmp_path / "clone"
    (clone / "notebooks").mkdir(parents=True)
    source = ROOT / "notebooks" / "tour.ipynb"
    shutil.copy(source, clone / "notebooks" / "tour.ipynb")
    notebook = nbformat.read(source, as_version=4)
    setup = next(cell for cell in notebook.cells if "OUT =" in cell.source)
    notebook.cells = [setup, nbformat.v4.new_code_cell("print(OUT.resolve())")]
    NotebookClient(notebook, timeout=120, kernel_name="python3", resources={
        "metadata": {"path": str(clone / "notebooks")}}).execute()
    printed = notebook.cells[-1].outputs[0]["text"].strip()
    assert printed == str((clone / "out").resolve())
    assert (clone / "out").is_dir()
    assert not (clone / "notebooks" / "out").exists()


def test_the_readmes_headless_command_prints_no_kernel_warning(tmp_path):
    # The command as the README writes it (continuation lines joined,
    # comments dropped), its output moved to tmp_path, short runs.
    import re
    import shlex
    import subprocess
    import sys
    text = (ROOT / "README.md").read_text().replace("\\\n", " ")
    line = next(x for x in text.splitlines() if "nbconvert --to notebook"
                in x and "--execute" in x)
    words = shlex.split(line, comments=True)
    assert QUIET_KERNEL[0] in " ".join(words)
    words[0] = os.path.join(os.path.dirname(sys.executable), "jupyter")
    words[words.index("--output") + 1] = str(tmp_path / "tour.ipynb")
    run = subprocess.run(words, cwd=ROOT, capture_output=True, text=True,
                         env=dict(os.environ, DRAKE_ADAPTIVE_QUICK="1",
                                  DRAKE_ADAPTIVE_OUT=str(tmp_path)),
                         timeout=900)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "without encryption" not in run.stderr
    assert not re.search(r"WARNING", run.stderr), run.stderr
    ran = nbformat.read(tmp_path / "tour.ipynb", as_version=4)
    assert all(cell.execution_count for cell in ran.cells
               if cell.cell_type == "code")
