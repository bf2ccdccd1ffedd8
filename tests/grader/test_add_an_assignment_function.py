"""Adding an assignment function takes the five hand edits of docs/add-an-assignment-function.md.

In a copy of the tree (kinlib/, autograder/, data/, notebooks/) the test
makes exactly those edits for a dummy function ``scaled_lengths`` (the bone
lengths times a factor, worth 2 points taken from line_search), builds its
notebook from the text, and grades two submissions of it with the grader in
bubblewrap: the right one gets the 2 points, a wrong one none, and the
functions graded beside it keep their points.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO

from autograder.distribute.visible import differences
from autograder.grader.reference_source import solution_source

NAME = "scaled_lengths"
NOTEBOOK = "03-forward-kinematics"

TABLE_ROW = '''    AssignmentFunction("scaled_lengths", "03-forward-kinematics.ipynb", 2,
                       "(m,) the bone lengths times factor"),
)
'''
STUB = '''from ._not_written import not_written


def scaled_lengths(skeleton, factor):
    """The bones' lengths, times ``factor``.

    Parameters
    ----------
    skeleton : list of m Bone
    factor : float

    Returns
    -------
    (m,) float ndarray
        ``factor * skeleton[i].length`` for each bone i.
    """
    not_written("scaled_lengths")
'''
REFERENCE = '''import numpy as np

from kinlib.assignment import scaled_lengths as _stub

from ._spec import specified_by


@specified_by(_stub)
def scaled_lengths(skeleton, factor):
    return factor * np.array([bone.length for bone in skeleton], dtype=float)
'''
CASES = '''"""Cases for scaled_lengths: random skeletons, factors of both signs."""
from kinlib.random_skeleton import random_skeleton

from autograder import reference

from .common import Case, close_to, scale_of

# The rule: autograder/grader/cases/common.py, "tolerances". One product per entry.
RELATIVE_TOLERANCE = {"lengths": 1e-12}


def cases(rng):
    result = []
    for k, factor in enumerate((2.0, -0.5)):
        skeleton = random_skeleton(rng, 4)
        expected = reference.scaled_lengths(skeleton, factor)
        result.append(Case(id=f"scaled_lengths/random-{k}", function="scaled_lengths",
                           args=(skeleton, factor),
                           check=close_to(expected, RELATIVE_TOLERANCE["lengths"] * scale_of(expected))))
    return result
'''
NOTEBOOK_CELLS = '''
%% md
Now the lengths of the bones, scaled.

%% answer scaled_lengths
%% check scaled_lengths
%% tests scaled_lengths
'''
SCALED_LENGTHS = '''
def scaled_lengths(skeleton, factor):
    return np.array([factor * bone.length for bone in skeleton])
'''
GRADE = '''
import json, sys
import autograder
from autograder.grader.grade import grade_submission
names = ["euler_angles_to_transform", "scaled_lengths"]
graded = {path: grade_submission(path, functions=names) for path in sys.argv[1:]}
print("REPORT " + json.dumps({"reports": {path: report.by_function() for path, report in graded.items()},
                              "sandbox": [report.sandbox for report in graded.values()],
                              "grader": autograder.__file__}))
'''


def _contents(tree: Path) -> dict:
    return {path: path.read_bytes() for path in tree.rglob("*") if path.is_file()}


def _edit(path: Path, old: str, new: str):
    text = path.read_text(encoding="utf-8")
    assert text.count(old) == 1, f"{path}: {old!r} is not there once"
    path.write_text(text.replace(old, new), encoding="utf-8")


@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Path:
    """A copy of the tree with the five edits of the checklist made for ``scaled_lengths``."""
    tree = tmp_path_factory.mktemp("tree")
    for name in ("kinlib", "autograder", "data", "notebooks"):
        shutil.copytree(REPO / name, tree / name,
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.ipynb", "*.so"))
    before = _contents(tree)
    # 1. the table: a row at the end, its 2 points taken from line_search
    table = tree / "kinlib" / "assignment" / "functions.py"
    _edit(table, '''AssignmentFunction("line_search", "07-ik-solver.ipynb", 12,''',
          '''AssignmentFunction("line_search", "07-ik-solver.ipynb", 10,''')
    _edit(table, '''bonus=True),\n)\n''', '''bonus=True),\n''' + TABLE_ROW)
    # 2.-4. the stub, the reference, the cases
    (tree / "kinlib" / "assignment" / f"{NAME}.py").write_text(STUB, encoding="utf-8")
    (tree / "autograder" / "reference" / f"{NAME}.py").write_text(REFERENCE, encoding="utf-8")
    (tree / "autograder" / "grader" / "cases" / f"{NAME}.py").write_text(CASES, encoding="utf-8")
    # 5. the notebook's text
    with (tree / "notebooks" / "text" / f"{NOTEBOOK}.txt").open("a", encoding="utf-8") as text:
        text.write(NOTEBOOK_CELLS)
    after = _contents(tree)
    assert len([path for path in after if before.get(path) != after[path]]) == 5
    return tree


def _run(tree: Path, *arguments: str) -> subprocess.CompletedProcess:
    env = {"PATH": os.environ["PATH"], "HOME": str(tree), "LANG": "C.UTF-8", "PYTHONPATH": str(tree),
           "XDG_CACHE_HOME": str(tree / "cache"), "KINLIB_COURSE_DATA": "none"}
    if "KIN_SANDBOX" in os.environ:   # conftest's opt-in where bubblewrap does not work (never in CI)
        env["KIN_SANDBOX"] = os.environ["KIN_SANDBOX"]
    return subprocess.run([sys.executable, *arguments], cwd=tree, env=env, capture_output=True,
                          text=True, timeout=300)


def test_the_five_edits_give_a_function_every_list_knows(tree):
    done = _run(tree, "-c", "from kinlib import assignment; from autograder.grader import cases; "
                            "from autograder import reference; import json; print(json.dumps("
                            "[assignment.FUNCTION_NAMES, cases.POINTS, reference.__all__]))")
    assert done.returncode == 0, done.stderr[-2000:]
    names, points, in_reference = json.loads(done.stdout)
    assert names[-1] == NAME and in_reference[-1] == NAME
    assert points[NAME] == 2 and points["line_search"] == 10 and sum(points.values()) == 100


def test_its_notebook_gets_the_answer_and_the_autograded_cell_worth_its_points(tree):
    done = _run(tree, "notebooks/build.py")
    assert done.returncode == 0, done.stderr[-2000:]
    cells = json.loads((tree / "notebooks" / "source" / f"{NOTEBOOK}.ipynb").read_text())["cells"]
    grades = {cell["metadata"]["nbgrader"]["grade_id"]: cell["metadata"]["nbgrader"].get("points")
              for cell in cells if "nbgrader" in cell["metadata"]}
    assert f"answer-{NAME}" in grades and grades[f"tests-{NAME}"] == 2


def test_the_grader_grades_it_and_the_function_beside_it_keeps_its_points(tree):
    euler = solution_source("euler_angles_to_transform")
    (tree / "right.py").write_text("import numpy as np\n\n" + euler + SCALED_LENGTHS, encoding="utf-8")
    (tree / "wrong.py").write_text("import numpy as np\n\n" + euler
                                   + SCALED_LENGTHS.replace("factor * bone.length", "bone.length"),
                                   encoding="utf-8")
    done = _run(tree, "-c", GRADE, "right.py", "wrong.py")
    assert done.returncode == 0, done.stderr[-3000:]
    report = json.loads(done.stdout.split("REPORT ", 1)[1])
    assert Path(report["grader"]).is_relative_to(tree)   # the copy's grader, not REPO's
    if "KIN_SANDBOX" not in os.environ:
        assert all(s.startswith("submissions run in bubblewrap") for s in report["sandbox"]), report["sandbox"]
    right, wrong = report["reports"]["right.py"], report["reports"]["wrong.py"]
    assert right[NAME] == [2, 2] and wrong[NAME] == [0, 2]
    assert right["euler_angles_to_transform"] == wrong["euler_angles_to_transform"] == [8, 8]


def test_make_visible_adds_its_cases_and_leaves_every_other_functions_as_they_were(tree):
    done = _run(tree, "-m", "autograder.distribute.visible", "write")
    assert done.returncode == 0, done.stderr[-2000:]
    visible = json.loads((tree / "kinlib" / "visible_cases.json").read_text())
    committed = json.loads((REPO / "kinlib" / "visible_cases.json").read_text())
    assert [case["id"] for case in visible.pop(NAME)] == ["random-0", "random-1"]
    # line_search's points moved to the new function; its cases (seeded by place) did not,
    # nor any other's (equal up to the last bits, as `make visible`'s own check allows)
    assert visible.keys() == committed.keys() and differences(committed, visible) == []
