"""The design notebooks (notebooks/*.ipynb) run top to bottom without error.

Each notebook is executed in a fresh kernel (nbclient, the kernel "python3" of ipykernel, i.e.
this interpreter), with notebooks/ as the working directory. A cell that raises, including
the notebooks' own asserts against a second method, fails the test. Parametrised per
notebook, so pytest-xdist spreads them over the workers.
"""

from pathlib import Path

import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
EXPECTED = (
    "01_derivation.ipynb",
    "02_operating_range.ipynb",
    "03_optimise_and_pareto.ipynb",
    "04_open_loop_control.ipynb",
)
#: per-cell limit [s]: each notebook runs in seconds; the limit only stops a hung kernel
CELL_TIMEOUT = 300


def test_the_notebooks_are_there():
    assert sorted(p.name for p in NOTEBOOKS.glob("*.ipynb")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", EXPECTED)
def test_notebook_runs(name, monkeypatch):
    import nbformat
    from nbclient import NotebookClient

    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    client = NotebookClient(
        nb,
        timeout=CELL_TIMEOUT,
        kernel_name="python3",
        resources={"metadata": {"path": str(NOTEBOOKS)}},
    )
    client.execute()
    errors = [
        out
        for cell in nb.cells
        if cell.cell_type == "code"
        for out in cell.get("outputs", [])
        if out.get("output_type") == "error"
    ]
    assert not errors, errors
