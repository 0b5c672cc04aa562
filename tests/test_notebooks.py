"""Every notebook runs top to bottom (nbclient), all together well within five minutes."""

from __future__ import annotations

import datetime
import pathlib

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = sorted((pathlib.Path(__file__).resolve().parent.parent / "notebooks").glob("*.ipynb"))


def test_there_are_four_notebooks():
    assert [p.name[:2] for p in NOTEBOOKS] == ["01", "02", "03", "04"]


def _cells_seconds(nb) -> float:
    """The kernel's time on the code cells: from each cell's execute_input to its execute_reply, as
    nbclient records them (the cells' ``execution`` metadata)."""
    total = 0.0
    for cell in nb.cells:
        if cell.cell_type == "code":
            times = cell.metadata["execution"]
            start, end = (datetime.datetime.fromisoformat(times[key].replace("Z", "+00:00"))
                          for key in ("iopub.execute_input", "shell.execute_reply"))
            total += (end - start).total_seconds()
    return total


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs(notebook, tmp_path):
    """The bound is on the cells' own time, not on the wall clock around nbclient: with another
    test file running beside it, nbclient now and then waits out a cell's whole ``timeout`` for a
    message after the cell has replied, then goes on without an error (notebook 03, about one run
    in five with tests/test_robust.py beside it: its cells took ≈ 20 s, the client 60 s more with
    timeout=60, 400 s more with 400). The timeout (60 s, 7× the slowest cell) bounds that wait."""
    nb = nbformat.read(notebook, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=60, kernel_name="python3",
                                     resources={"metadata": {"path": str(notebook.parent)}})
    client.execute()
    assert _cells_seconds(nb) < 75  # four notebooks within five minutes together
    errors = [o for cell in nb.cells if cell.cell_type == "code" for o in cell.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors
    images = sum(1 for cell in nb.cells if cell.cell_type == "code" for o in cell.get("outputs", [])
                 if "image/png" in o.get("data", {}))
    assert images >= 1
