"""The tour notebook runs top to bottom, and is committed without outputs."""

import os
import shutil

import nbformat
import pytest

from conftest import ROOT

pytestmark = pytest.mark.slow  # runs the notebooks in a kernel

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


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
                            resources={"metadata": {"path": str(tmp_path)}})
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
