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


def _code_cells(path: Path) -> list[str]:
    """The code cells of a notebook, IPython magics (``%...``, ``!...``) left out."""
    return ["\n".join(line for line in cell.source.splitlines() if not line.lstrip().startswith(("%", "!")))
            for cell in nbformat.read(path, as_version=4).cells if cell.cell_type == "code"]


ALL_NOTEBOOKS = sorted((REPO / "notebooks").rglob("*.ipynb"))


@pytest.mark.parametrize("path", ALL_NOTEBOOKS, ids=[p.stem for p in ALL_NOTEBOOKS])
def test_no_notebook_asserts_or_pins_a_python_minor_version(path: Path):
    """Students have 3.12, 3.13, 3.14: a notebook may say "3.11 or newer", never "only 3.11"."""
    import ast
    for source in _code_cells(path):
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, ast.Assert):
                assert "version_info" not in ast.unparse(node.test), (path.name, ast.unparse(node))
            if isinstance(node, ast.Compare) and "version_info" in ast.unparse(node):
                assert not any(isinstance(op, (ast.Eq, ast.NotEq, ast.LtE)) for op in node.ops), \
                    (path.name, ast.unparse(node))


def _welcome_set_up_cell() -> str:
    return next(source for source in _code_cells(REPO / "notebooks" / "source" / "01-welcome.ipynb")
                if "version_info" in source)


@pytest.mark.parametrize("version, says", [((3, 10, 4), True), ((3, 11, 0), False), ((3, 14, 1), False)])
def test_the_set_up_cell_says_kindly_only_when_python_is_older_than_3_11(version, says):
    """The cell run as if on another Python (``sys.version_info`` replaced before it runs, after
    its imports are loaded: libraries branch on the version at import): on 3.10 a friendly
    line, on 3.11 and 3.14 none; never an exception."""
    pretend = f"import importlib.metadata, pathlib, sys, kinlib\nsys.version_info = {version!r}\nsys.version = {'.'.join(map(str, version))!r}\n"
    done = subprocess.run([sys.executable, "-c", pretend + _welcome_set_up_cell()], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert ("needs Python 3.11 or newer; this kernel runs " in done.stdout) == says, done.stdout
    assert "numpy" in done.stdout   # it went on to print the versions
