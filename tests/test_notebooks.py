"""Notebooks: generated from demos/notebook_*.py, stored without outputs, and executed here on
coarse meshes (serially: a notebook kernel is its own process, outside mpirun)."""

import os

import jupytext
import nbformat
import pytest
from mpi4py import MPI

from conftest import ROOT

SOURCES = sorted((ROOT / "demos").glob("notebook_*.py"))


def notebook_for(source):
    return ROOT / "notebooks" / f"{source.stem.removeprefix('notebook_')}.ipynb"


def test_every_figure_notebook_exists():
    assert {s.stem for s in SOURCES} >= {"notebook_fig5a", "notebook_fig7", "notebook_fig8",
                                         "notebook_fig9", "notebook_validation"}


@pytest.mark.parametrize("source", SOURCES, ids=lambda p: p.stem)
def test_stored_notebook_matches_its_source_without_outputs(source):
    stored = nbformat.read(notebook_for(source), as_version=4)
    generated = jupytext.read(source)
    assert [c.source for c in stored.cells] == [c.source for c in generated.cells], (
        "regenerate with `make notebooks`")
    for cell in stored.cells:
        assert not cell.get("outputs"), "notebooks are stored without outputs"


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="kernels run outside mpirun")
@pytest.mark.parametrize("source", SOURCES, ids=lambda p: p.stem)
def test_notebook_runs_on_coarse_meshes(source, monkeypatch):
    from nbclient import NotebookClient

    monkeypatch.setenv("FSI_COARSE", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    for key in [k for k in os.environ if k.startswith(("OMPI_COMM_WORLD", "PMIX_"))]:
        monkeypatch.delenv(key)
    nb = jupytext.read(source)
    NotebookClient(nb, timeout=900, kernel_name="python3",
                   resources={"metadata": {"path": str(ROOT)}}).execute()
    errors = [o for c in nb.cells for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors
