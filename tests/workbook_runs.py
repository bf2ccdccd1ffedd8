"""The workbook's notebooks run as a student runs them: blank (as released) and filled in.

Used by tests/workbook/test_notebooks_run.py and tests/benchmarks/bench_workbook.py.

``student_copy(path, variant)``
    The notebook as a student has it, made by nbgrader's preprocessors in
    this process: ``"blank"`` (as released) or ``"filled"`` (the reference's
    answers).
``run_in_one_kernel(paths, variant, answers, environment)``
    Several notebooks one after the other in one kernel, each starting clean
    but for ``my-answers`` (``$KINLIB_ANSWERS``); one ``Run`` per notebook,
    with what its demos show (``PROBE``).
``run_alone(path, variant, answers, environment)``
    Run All in a kernel of its own, timed from the kernel's start.

Design notes: docs/internals.md, section tests/workbook_runs.py.
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import nbformat
from nbclient import NotebookClient

REPO = Path(__file__).resolve().parents[1]
WORKBOOK = sorted((REPO / "notebooks" / "source").glob("*.ipynb")) + sorted(
    (REPO / "notebooks" / "bonus").glob("*.ipynb"))
"""The notebooks a student works through, in order: 01 to 07, then the bonus 08."""
VARIANTS = ("blank", "filled")
CELL_TIMEOUT = 300

PROBE = '''
import gc as _gc, json as _json
import ipywidgets as _widgets
from IPython.display import display as _display
from kinlib.views import KeyframeEditor as _Editor, PoseSliders as _Sliders, RigView as _View


def _what_it_shows(widget):
    view = widget.view
    shown = {"rig": view.rig.name, "message": view.message}
    sliders = getattr(widget, "sliders", None)
    if isinstance(sliders, _Sliders):
        bone = sliders.bone
        shown.update(kind="pose", bone=bone,
                     movable=[not s.disabled for s in sliders.sliders[3 * bone:3 * bone + 3]],
                     angles=sliders.angles[3 * bone:3 * bone + 3].tolist())
    elif isinstance(sliders, list):
        shown.update(kind="euler", formula=widget.formula.value)
    elif getattr(widget, "player", None) is not None:
        shown.update(kind="animation", player_message=widget.player.message)
    elif getattr(widget, "targets", None) is not None:
        shown.update(kind="ik")
    return shown


_shown = {}
for _object in _gc.get_objects():   # a closed widget (of an earlier notebook) has no comm: skipped
    if (isinstance(_object, _widgets.Widget) and getattr(_object, "comm", None) is not None
            and isinstance(getattr(_object, "view", None), _View)):
        _shown[_object.model_id] = _what_it_shows(_object)
    elif isinstance(_object, _Editor) and getattr(_object.widget, "comm", None) is not None:
        _shown[_object.widget.model_id] = {"kind": "editor", "message": _object.message,
                                           "rig": _object.rig.name}
_display({"application/json": _shown}, raw=True)
'''
"""A cell run after each notebook: ``{model id of a displayed demo: what it shows}``."""


def _clearing_cell(answers: Path, environment: dict) -> str:
    settings = "".join(f"os.environ[{k!r}] = {v!r}\n" for k, v in environment.items())
    return ("%reset -f\n"
            "import gc, os\n"
            "import ipywidgets, matplotlib.pyplot, kinlib.workbook\n"
            "ipywidgets.Widget.close_all()\n"
            "matplotlib.pyplot.close('all')\n"
            "kinlib.workbook.forget()\n"
            f"os.environ['KINLIB_ANSWERS'] = {str(answers)!r}\n"
            + settings + "gc.collect()\n")


def student_copy(path: Path, variant: str):
    """The notebook at ``path`` as a student has it, ``"blank"`` or ``"filled"`` (module docstring)."""
    from nbgrader.preprocessors import ClearHiddenTests, ClearSolutions

    if variant not in VARIANTS:
        raise ValueError(f"student_copy: variant must be one of {VARIANTS}, got {variant!r}")
    notebook = nbformat.read(path, as_version=4)
    ClearHiddenTests().preprocess(notebook, {})
    if variant == "blank":
        ClearSolutions().preprocess(notebook, {})
    return notebook


@dataclass
class Run:
    """One notebook's run: its cells with their outputs, and what its demos showed."""

    name: str
    variant: str
    cells: list
    seconds: float
    shown: dict = field(default_factory=dict)

    @property
    def errors(self) -> list[str]:
        """``"cell N: Error: message"`` for each cell that raised."""
        return [f"cell {number}: {output.ename}: {output.evalue}"
                for number, cell in enumerate(self.cells) if cell.cell_type == "code"
                for output in cell.get("outputs", []) if output.output_type == "error"]

    def printed(self, number: int) -> str:
        """What code cell ``number`` printed (its stdout)."""
        return "".join(output.get("text", "") for output in self.cells[number].get("outputs", [])
                       if output.output_type == "stream" and output.name == "stdout")

    def demos_of(self, number: int) -> list[dict]:
        """What the demos displayed by cell ``number`` show (from the probe)."""
        ids = [output["data"]["application/vnd.jupyter.widget-view+json"]["model_id"]
               for output in self.cells[number].get("outputs", [])
               if "application/vnd.jupyter.widget-view+json" in output.get("data", {})]
        return [self.shown[model_id] for model_id in ids if model_id in self.shown]


def _seconds(cells) -> float:
    """Wall time from the first cell's start to the last one's reply (nbclient's timing)."""
    from datetime import datetime

    stamps = [cell.metadata.get("execution", {}) for cell in cells if cell.cell_type == "code"]
    start = next((s["iopub.execute_input"] for s in stamps if "iopub.execute_input" in s), None)
    end = next((s["shell.execute_reply"] for s in reversed(stamps) if "shell.execute_reply" in s), None)
    if start is None or end is None:
        return float("nan")
    parse = lambda text: datetime.fromisoformat(text.replace("Z", "+00:00"))  # noqa: E731
    return (parse(end) - parse(start)).total_seconds()


def run_in_one_kernel(paths, variant: str, answers: Path, environment: dict | None = None,
                      folder: Path | None = None) -> list[Run]:
    """Run the notebooks at ``paths`` in order in one kernel (module docstring).

    ``environment``: more of ``os.environ`` for every notebook (e.g.
    ``KINLIB_COURSE_DATA``); ``folder``: the working directory (default
    ``answers``' parent). Errors do not stop the run: each ``Run`` lists its own.
    """
    environment = dict(environment or {})
    folder = Path(folder or answers.parent)
    combined = nbformat.v4.new_notebook(metadata={"kernelspec": {"name": "python3", "language": "python",
                                                                 "display_name": "Python 3"}})
    spans = []
    for path in paths:
        notebook = student_copy(path, variant)
        combined.cells.append(nbformat.v4.new_code_cell(_clearing_cell(answers, environment)))
        first = len(combined.cells)
        combined.cells.extend(notebook.cells)
        spans.append((path.stem, first, len(combined.cells)))
        combined.cells.append(nbformat.v4.new_code_cell(PROBE))
    client = NotebookClient(combined, timeout=CELL_TIMEOUT, kernel_name="python3", allow_errors=True,
                            resources={"metadata": {"path": str(folder)}})
    client.execute(env=_kernel_environment(environment, answers))
    runs = []
    for name, first, end in spans:
        probe = combined.cells[end].get("outputs", [])
        shown = next((o["data"]["application/json"] for o in probe
                      if "application/json" in o.get("data", {})), {})
        runs.append(Run(name, variant, combined.cells[first:end], _seconds(combined.cells[first:end]),
                        shown))
    return runs


def _kernel_environment(environment: dict, answers: Path) -> dict:
    import os

    kernel = dict(os.environ, KINLIB_ANSWERS=str(answers), **environment)
    # this checkout's kinlib, wherever the notebook runs (not the one the venv has installed)
    kernel["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")]))
    kernel.pop("MPLBACKEND", None)     # the inline backend, as in Jupyter
    return kernel


def run_alone(path: Path, variant: str, answers: Path, environment: dict | None = None,
              folder: Path | None = None) -> tuple[float, list[str]]:
    """Run All of one notebook in a fresh kernel: ``(seconds from the kernel's start, errors)``."""
    environment = dict(environment or {})
    notebook = student_copy(path, variant)
    client = NotebookClient(notebook, timeout=CELL_TIMEOUT, kernel_name="python3", allow_errors=True,
                            resources={"metadata": {"path": str(folder or answers.parent)}})
    started = time.perf_counter()
    client.execute(env=_kernel_environment(environment, answers))
    seconds = time.perf_counter() - started
    run = Run(path.stem, variant, notebook.cells, seconds)
    return seconds, run.errors


def shown_json(run: Run) -> str:
    """The probe's record of a run, for a failing assertion's message."""
    return json.dumps(run.shown, indent=1)[:3000]
