"""The workbook's source notebooks run top to bottom without errors (headless).

They run in order with one answers folder, as a student's would: each
notebook's @student answers are loaded by the next ones.
"""
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from conftest import REPO

NOTEBOOKS = sorted((REPO / "notebooks" / "source").glob("*.ipynb"))
DEMO = REPO / "notebooks" / "demo" / "demo.ipynb"


@pytest.fixture(scope="module")
def answers(tmp_path_factory):
    return tmp_path_factory.mktemp("my-answers")


def test_there_is_a_workbook_of_seven_notebooks():
    assert [p.stem[:2] for p in NOTEBOOKS] == ["01", "02", "03", "04", "05", "06", "07"]


def test_committed_notebooks_are_built_from_their_text_sources():
    result = subprocess.run([sys.executable, str(REPO / "notebooks" / "build.py"), "--check"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


@pytest.mark.parametrize("path", NOTEBOOKS + [DEMO], ids=[p.stem for p in NOTEBOOKS + [DEMO]])
def test_notebook_runs_without_errors(path: Path, answers, tmp_path, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path))
    monkeypatch.setenv("KINLIB_ANSWERS", str(answers))
    notebook = nbformat.read(path, as_version=4)
    NotebookClient(notebook, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    errors = [o for c in notebook.cells if c.cell_type == "code"
              for o in c.get("outputs", []) if o.output_type == "error"]
    assert errors == []


@pytest.mark.parametrize("path", NOTEBOOKS + [DEMO], ids=[p.stem for p in NOTEBOOKS + [DEMO]])
def test_notebook_is_committed_without_outputs(path: Path):
    notebook = nbformat.read(path, as_version=4)
    for cell in notebook.cells:
        if cell.cell_type == "code":
            assert not cell.outputs and cell.execution_count is None
