"""The notebooks run from top to bottom at a small size: their `parameters` cell is replaced (as
papermill would inject it), each runs in a fresh kernel, and the checks inside them must hold.
Committed notebooks carry no outputs."""

from __future__ import annotations

import json
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"
SMALL = {
    "01_quickstart": 'WORLD = "complex_arena"',
    "02_exploration_and_learning": 'TRIALS = 96\nTRAIN = 64\nBEHAVIOUR = "move-forward"',
    "03_navigation": "STEPS = 4",
    "04_generalisation_and_systematic": "SIMPLE_TRIALS = 96\nSIZE = 2",
}


def test_every_notebook_is_tested_and_committed_without_outputs() -> None:
    names = sorted(p.stem for p in NOTEBOOKS.glob("*.ipynb"))
    assert names == sorted(SMALL)
    for name in names:
        nb = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4)
        code = [c for c in nb.cells if c.cell_type == "code"]
        assert all(not c.outputs and c.execution_count is None for c in code), f"{name} has committed outputs"
        assert sum("parameters" in c.metadata.get("tags", []) for c in code) == 1, f"{name}: one parameters cell"
        # nbformat 4.5 requires ids (a warning today, an error to come); read() would invent them.
        ids = [c.get("id") for c in json.loads((NOTEBOOKS / f"{name}.ipynb").read_text())["cells"]]
        assert all(ids) and len(set(ids)) == len(ids), f"{name}: every cell needs an id of its own"


@pytest.mark.parametrize("name", sorted(SMALL))
def test_notebook_runs_at_a_small_size(name: str, tmp_path: Path) -> None:
    nb = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4)
    for cell in nb.cells:
        if "parameters" in cell.metadata.get("tags", []):
            cell.source = SMALL[name]
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    assert any("image/png" in o.get("data", {}) for o in outputs), f"{name} drew no figure"
