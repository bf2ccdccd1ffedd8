"""make release: a student bundle without solutions that works up to the first blank."""
import json
import os
import shlex
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

from autograder.grader.cases import BONUS_POINTS, POINTS
from autograder.distribute.nbgrader_course import course_environment, run_nbgrader, write_course_config
from autograder.distribute.release import (build_release, changed_test_cells, find_solutions, main,
                                       validated_course_rigs)
from conftest import COURSE_DATA, REPO, require
from kinlib.course_data import COURSE_RIGS, course_rig_missing

RELEASED = ["01-welcome", "02-bones-and-euler-angles", "03-forward-kinematics", "04-keyframes",
            "05-skinning", "06-ik-energy-and-jacobian", "07-ik-solver"]


HAVE_COURSE_DATA = all((COURSE_DATA / f"{name}.json").is_file() for name in COURSE_RIGS)


@pytest.fixture(scope="module")
def bundle(tmp_path_factory):
    """The release as ``make release COURSE_DATA=...`` makes it where the course rigs are here
    (so every scan below also runs over them), else as ``make release``."""
    return build_release(tmp_path_factory.mktemp("release") / "bundle",
                         course_data=COURSE_DATA if HAVE_COURSE_DATA else None)


def test_bundle_has_the_notebooks_kinlib_data_and_student_files_but_no_autograder(bundle):
    assert sorted(p.stem for p in (bundle / "notebooks").glob("*.ipynb")) == RELEASED
    for name in ("kinlib/__init__.py", "kinlib/visible_cases.json", "data/hand.json",
                 "data/ik-optima.json", "README.md", "pyproject.toml", "environment.yml", "Makefile"):
        assert (bundle / name).is_file(), name
    assert not (bundle / "autograder").exists()
    assert "autograder" not in (bundle / "pyproject.toml").read_text()


def test_bundle_contains_no_solution_and_the_scan_would_find_one(bundle, tmp_path):
    assert find_solutions(bundle) == []
    # The scan is not blind: it finds every function's solution in the source notebooks ...
    leaks = find_solutions(REPO / "notebooks" / "source")
    for name in POINTS:
        assert any(name[:10] in leak or "solution lines" in leak for leak in leaks)
    assert sum("solution lines" in leak for leak in leaks) >= 10
    # ... and a solution pasted into a copy of the bundle.
    copy = shutil.copytree(bundle, tmp_path / "copy")
    reference = (REPO / "autograder" / "reference" / "forward_kinematics.py").read_text()
    (copy / "kinlib" / "helpers.py").write_text(reference)
    assert any("helpers.py" in leak for leak in find_solutions(copy))


def test_released_answer_cells_are_blank_and_tests_hidden(bundle):
    for path in sorted((bundle / "notebooks").glob("*.ipynb")):
        notebook = nbformat.read(path, as_version=4)
        for cell in notebook.cells:
            grade_id = cell.metadata.get("nbgrader", {}).get("grade_id", "")
            if grade_id.startswith("answer-"):
                assert "YOUR CODE HERE" in cell.source and "@student" in cell.source
            if grade_id.startswith("tests-"):
                assert "points(" not in cell.source


def _test_cells(path):
    notebook = nbformat.read(path, as_version=4)
    return {cell.metadata.nbgrader["grade_id"]: cell for cell in notebook.cells
            if cell.metadata.get("nbgrader", {}).get("grade") and cell.cell_type == "code"}


def test_released_test_cells_are_the_source_cells_so_nbgraders_checksums_match(bundle):
    """nbgrader stores a test cell's checksum from the source; the released cell must have
    the same one, or every autograde warns "checksum has changed" for untouched cells."""
    from nbgrader.utils import compute_checksum

    assert changed_test_cells(bundle / "notebooks", REPO / "notebooks" / "source") == []
    assert changed_test_cells(bundle / "notebooks" / "bonus", REPO / "notebooks" / "bonus") == []
    compared = 0
    for folder, source in ((bundle / "notebooks", "source"), (bundle / "notebooks" / "bonus", "bonus")):
        for path in sorted(folder.glob("*.ipynb")):
            for grade_id, cell in _test_cells(REPO / "notebooks" / source / path.name).items():
                released = _test_cells(path)[grade_id]
                assert compute_checksum(cell) == released.metadata.nbgrader["checksum"] \
                    == compute_checksum(released), (path.name, grade_id)
                assert "hidden_checks(" in released.source and "HIDDEN" not in released.source
                compared += 1
    assert compared == len(POINTS) + len(BONUS_POINTS)   # the assignment's and the bonus functions


def test_a_hidden_part_stripped_from_a_test_cell_is_found(bundle, tmp_path):
    copy = shutil.copytree(REPO / "notebooks" / "source", tmp_path / "source")
    path = copy / "03-forward-kinematics.ipynb"
    notebook = nbformat.read(path, as_version=4)
    cell = _test_cells(path)["tests-forward_kinematics"]
    for original in notebook.cells:
        if original.metadata.get("nbgrader", {}).get("grade_id") == "tests-forward_kinematics":
            original.source = cell.source + "\n### BEGIN HIDDEN TESTS\nassert True\n### END HIDDEN TESTS"
    nbformat.write(notebook, path)
    assert changed_test_cells(bundle / "notebooks", copy) == [
        "03-forward-kinematics.ipynb: tests-forward_kinematics"]


def test_the_released_test_cell_grades_nothing_where_only_the_release_is(bundle, tmp_path):
    """The release's test cell, run with the bundle's kinlib: one line and no score; under
    nbgrader's autograde (where the course's nbgrader did not put the grader's call in), an error."""
    cell = _test_cells(bundle / "notebooks" / "03-forward-kinematics.ipynb")["tests-forward_kinematics"]
    program = ("forward_kinematics = lambda skeleton: None\n"
               + cell.source.replace("hidden_checks(", "print('score', hidden_checks(", 1) + ")\n"
               "import kinlib.hidden_checks\nprint(kinlib.hidden_checks.__file__)\n")
    env = {**os.environ, "PYTHONPATH": str(bundle), "MPLBACKEND": "Agg"}
    env.pop("NBGRADER_EXECUTION", None)
    done = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, timeout=120,
                          cwd=tmp_path, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    lines = done.stdout.splitlines()
    assert lines[0].startswith("forward_kinematics: the grader's cases run when your TA grades")
    assert lines[1:] == ["score None", str(bundle / "kinlib" / "hidden_checks.py")]
    done = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, timeout=120,
                          cwd=tmp_path, env={**env, "NBGRADER_EXECUTION": "autograde"})
    assert done.returncode != 0 and "not graded" in done.stderr
    assert "score" not in done.stdout


def _run(path, bundle, tmp_path, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", str(bundle))   # the bundle's kinlib, not the repo's
    monkeypatch.setenv("KINLIB_ANSWERS", str(tmp_path / "my-answers"))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(notebook, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}})
    try:
        client.execute()
    except CellExecutionError as error:
        return notebook, str(error)
    return notebook, None


@pytest.mark.parametrize("name", RELEASED)
def test_released_notebook_runs_to_its_end_and_each_check_says_what_to_write(name, bundle, tmp_path,
                                                                             monkeypatch):
    """Issue 27: a check of an unwritten function says so in one line and Run All goes on."""
    notebook, error = _run(bundle / "notebooks" / f"{name}.ipynb", bundle, tmp_path, monkeypatch)
    assert error is None
    checks = [c for c in notebook.cells
              if c.metadata.get("nbgrader", {}).get("grade_id", "").startswith("check-")]
    assert bool(checks) == (name != "01-welcome")
    for cell in checks:
        printed = "".join(o.get("text", "") for o in cell.outputs if o.output_type == "stream")
        assert printed.endswith("is not written yet: write it in the cell above, then run this cell again\n")
    json.dumps(notebook)  # outputs are plain JSON


def test_nbgrader_gives_the_source_full_marks_and_the_untouched_release_zero(tmp_path):
    from nbgrader.api import Gradebook

    root = tmp_path / "course"
    root.mkdir()
    env = course_environment(root)
    write_course_config(root, "kinematics-workbook", timeout=300)
    source = root / "source" / "workbook"
    shutil.copytree(REPO / "notebooks" / "source", source)
    run_nbgrader(["generate_assignment", "workbook"], root, env)
    shutil.copytree(source, root / "submitted" / "teacher" / "workbook")
    shutil.copytree(root / "release" / "workbook", root / "submitted" / "blank" / "workbook")
    run_nbgrader(["autograde", "workbook"], root, env)
    with Gradebook("sqlite:///" + str(root / "gradebook.db"), course_id="kinematics-workbook") as book:
        scores = {}
        for student in ("teacher", "blank"):
            grades = [g for nb in book.find_submission("workbook", student).notebooks for g in nb.grades
                      if g.name.startswith("tests-")]
            scores[student] = {g.name[len("tests-"):]: g.auto_score for g in grades}
    assert scores["teacher"] == {name: float(points) for name, points in POINTS.items()}
    assert scores["blank"] == {name: 0.0 for name in POINTS}
    for student in ("teacher", "blank"):
        for path in (root / "autograded" / student / "workbook").glob("*.ipynb"):
            notebook = nbformat.read(path, as_version=4)
            for cell in notebook.cells:
                if cell.metadata.get("nbgrader", {}).get("grade_id", "").startswith("tests-"):
                    assert not any(o.output_type == "error" for o in cell.outputs), (student, path.name)


def test_every_question_reaches_students_with_its_text_and_an_answer_cell(bundle):
    asked = sum(path.read_text().count("\n%% question ") for path in (REPO / "notebooks" / "text").glob("0*.txt"))
    found = 0
    for path in sorted((bundle / "notebooks").rglob("*.ipynb")):
        cells = nbformat.read(path, as_version=4).cells
        ids = [c.metadata.get("nbgrader", {}).get("grade_id", "") for c in cells]
        for k, grade_id in enumerate(ids):
            if not grade_id.endswith("-question"):
                continue
            found += 1
            question, answer = cells[k], cells[k + 1]
            assert question.cell_type == "markdown" and "?" in question.source, (path.name, grade_id)
            assert question.metadata["nbgrader"]["locked"] and not question.metadata["nbgrader"]["solution"]
            assert ids[k + 1] == grade_id[:-len("-question")]
            assert answer.metadata["nbgrader"]["grade"] and answer.metadata["nbgrader"]["solution"]
            assert answer.source.strip() == "YOUR ANSWER HERE"
    assert found == asked >= 5


def test_the_set_up_cell_runs_where_only_the_release_is_installed(bundle):
    """01's first cell prints versions: it must not ask for a distribution the release does
    not install (it asked for this repo's "kinematics-workbook", which students never have)."""
    dependencies = tomllib.loads((bundle / "pyproject.toml").read_text())["project"]["dependencies"]
    installed = sorted({d.split(">")[0].split("<")[0].split("=")[0].strip().lower() for d in dependencies})
    cell = next(c for c in nbformat.read(bundle / "notebooks" / "01-welcome.ipynb", as_version=4).cells
                if c.cell_type == "code" and "version" in c.source)
    only_the_release = (
        "import importlib.metadata as metadata\n"
        f"installed, real = {installed!r}, metadata.version\n"
        "def version(name):\n"
        "    if name.lower() not in installed:\n"
        "        raise metadata.PackageNotFoundError(name)\n"
        "    return real(name)\n"
        "metadata.version = version\n")
    done = subprocess.run([sys.executable, "-c", only_the_release + cell.source], capture_output=True,
                          text=True, timeout=120, cwd=bundle / "notebooks",
                          env={**os.environ, "PYTHONPATH": str(bundle)})
    assert done.returncode == 0, done.stderr[-2000:]
    assert "numpy" in done.stdout and str(bundle / "kinlib") in done.stdout


def test_the_behaviour_scan_finds_an_answer_whatever_its_name(bundle, tmp_path):
    from autograder.distribute.release import find_answers_by_behaviour
    assert find_answers_by_behaviour(bundle) == []
    copy = shutil.copytree(bundle, tmp_path / "copy", ignore=shutil.ignore_patterns("data", "notebooks"))
    shutil.copytree(bundle / "data", copy / "data")
    (copy / "kinlib" / "handy.py").write_text(   # copy_skeleton_at, under another name
        "def pose_bones(bones, angles):\n"
        "    import numpy as np\n"
        "    angles = np.asarray(angles, dtype=float).reshape(-1)\n"
        "    if angles.size != 3 * len(bones):\n"
        "        raise ValueError('3 angles per bone')\n"
        "    posed = [bone.copy() for bone in bones]\n"
        "    for i, bone in enumerate(posed):\n"
        "        bone.xzx = angles[3 * i:3 * i + 3].copy()\n"
        "    return posed\n")
    assert find_answers_by_behaviour(copy) == [
        "kinlib.handy.pose_bones passes every visible case of copy_skeleton_at"]


# ---- the course's rigs in the release (make release COURSE_DATA=DIR) ---------------

def _without_course_data(bundle, env=None):
    """os.environ for a child without $KINLIB_COURSE_DATA or $COURSE_DATA (and ``env`` added)."""
    kept = {k: v for k, v in os.environ.items() if k not in ("KINLIB_COURSE_DATA", "COURSE_DATA")}
    return {**kept, "PYTHONPATH": str(bundle), "MPLBACKEND": "Agg", **(env or {})}


def test_the_release_bundles_the_course_rigs_where_its_kinlib_finds_them(bundle):
    require(HAVE_COURSE_DATA, f"course rigs not found in {COURSE_DATA}")
    bundled = sorted(p.name for p in (bundle / "course-data").iterdir())
    assert bundled == sorted(p.name for p in COURSE_DATA.iterdir() if p.is_file())
    assert all(stat_mode == 0o644 for stat_mode in
               (os.stat(bundle / "course-data" / name).st_mode & 0o777 for name in bundled))
    done = subprocess.run([sys.executable, "-c", "from kinlib.course_data import course_rig_file\n"
                           "for name in ('robot-arm', 'ikea-lamp', 'chimpanzee-hand'):\n"
                           "    print(course_rig_file(name))"],
                          cwd=bundle, env=_without_course_data(bundle), capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == [str(bundle / "course-data" / f"{name}.json") for name in COURSE_RIGS]


def _bad_course_data(tmp_path, kind):
    """A folder of the course rigs' names holding our own rigs (which read_rig accepts), spoilt by ``kind``."""
    from kinlib import bundled_rig, write_rig
    folder = tmp_path / "rigs"
    if kind == "not a folder":
        return folder
    folder.mkdir()
    for name in COURSE_RIGS:
        write_rig(folder / f"{name}.json", bundled_rig("robot-arm"))
    if kind == "a rig missing":
        (folder / "ikea-lamp.json").unlink()
    elif kind == "a rig broken":
        (folder / "chimpanzee-hand.json").write_text('{"bones": 3}')
    return folder


@pytest.mark.parametrize("kind, said", [
    ("not a folder", "is not a folder: give the folder that holds the course's rigs"),
    ("a rig missing", "has no ikea-lamp.json: it must hold every course rig"),
    ("a rig broken", "chimpanzee-hand.json"),
])
def test_bad_course_data_is_refused_before_building_naming_the_folder(kind, said, tmp_path, capsys, monkeypatch):
    folder = _bad_course_data(tmp_path, kind)
    with pytest.raises(ValueError, match="course data") as raised:
        validated_course_rigs(folder)
    assert str(folder) in str(raised.value) and said in str(raised.value)
    # The command line, as `make release COURSE_DATA=DIR` runs it (make puts COURSE_DATA in
    # the recipe's environment), stops with status 2 and that message, and builds nothing.
    monkeypatch.setenv("COURSE_DATA", str(folder))
    assert main(["--out", str(tmp_path / "out")]) == 2
    assert said in capsys.readouterr().err and not (tmp_path / "out").exists()


def test_a_folder_with_every_rig_is_accepted(tmp_path):
    folder = _bad_course_data(tmp_path, "good")
    assert validated_course_rigs(folder) == folder.resolve()


def _chimpanzee_cell(bundle):
    return next(c.source for c in nbformat.read(bundle / "notebooks" / "05-skinning.ipynb", as_version=4).cells
                if c.cell_type == "code" and "course_rig_file(" in c.source)


STAND_INS = "import numpy as np\nfrom kinlib import bundled_rig\nrig_demo = lambda rig: None\n"


def test_notebook_05_without_the_rigs_says_in_one_line_where_it_looked_and_what_to_set(bundle, tmp_path):
    """The release unpacked with no course-data/ and no ../shared/course-data beside it."""
    unpacked = shutil.copytree(bundle, tmp_path / "unpacked" / "release",
                               ignore=shutil.ignore_patterns("course-data"))
    done = subprocess.run([sys.executable, "-c", STAND_INS + _chimpanzee_cell(unpacked)],
                          cwd=unpacked / "notebooks", env=_without_course_data(unpacked),
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr[-2000:]
    first, *rest = done.stdout.splitlines()
    assert first.startswith(course_rig_missing("chimpanzee-hand", environ={}).split(" nor in ")[0][:30])
    for looked in (unpacked / "course-data", tmp_path / "unpacked" / "shared" / "course-data"):
        assert str(looked) in first
    assert "set KINLIB_COURSE_DATA" in first
    assert rest and rest[0].startswith("hand-without-weights.json:")   # and it went on with our hand


def test_notebook_05_uses_the_bundled_chimpanzee_hand(bundle):
    require(HAVE_COURSE_DATA, f"course rigs not found in {COURSE_DATA}")
    done = subprocess.run([sys.executable, "-c", STAND_INS + _chimpanzee_cell(bundle)],
                          cwd=bundle / "notebooks", env=_without_course_data(bundle),
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.startswith("chimpanzee-hand.json:") and "rows sum to 1: True" in done.stdout


# ---- the release's README: the plain commands for a machine without make ----------

def _plain_commands(readme_text: str, language: str) -> list[str]:
    """The lines of the ``language`` code block in the README's "Without make" section."""
    section = readme_text.split("\n## Without make", 1)[1].split("\n## ", 1)[0]
    block = section.split(f"```{language}\n", 1)[1].split("```", 1)[0]
    return [line.strip() for line in block.splitlines() if line.strip()]


README_TEXT = (REPO / "autograder" / "distribute" / "release_files" / "README.md").read_text()


def test_the_windows_commands_are_the_linux_ones_with_windows_paths():
    linux, windows = _plain_commands(README_TEXT, "sh"), _plain_commands(README_TEXT, "bat")
    assert linux[0] == "python3 -m venv .venv" and windows[0] == "python -m venv .venv"
    assert [line.replace(".venv\\Scripts\\", ".venv/bin/") for line in windows[1:]] == linux[1:]
    assert linux[-1] == ".venv/bin/python -m jupyterlab notebooks"
    assert any("--require-hashes --no-deps -r requirements.txt" in line for line in linux)
    assert any("--no-deps --no-build-isolation -e ." in line for line in linux)


RUN_WELCOME = """
import json, sys
import nbformat
from nbclient import NotebookClient
notebook = nbformat.read("01-welcome.ipynb", as_version=4)
NotebookClient(notebook, timeout=300, kernel_name="python3", resources={"metadata": {"path": "."}}).execute()
print(json.dumps([[o.get("text", "") if o.output_type == "stream" else o.output_type
                   for o in cell.get("outputs", [])] for cell in notebook.cells if cell.cell_type == "code"]))
"""


def test_the_readmes_plain_commands_install_a_working_workbook_with_make_off_the_path(bundle, tmp_path):
    """Follows the Linux/macOS block of the release's README, taken from the README's own text,
    in a copy of the built release, with a PATH that has no ``make`` on it.

    To keep it fast, the new venv sees this test venv's packages: right after the README's
    ``python3 -m venv .venv`` a ``.pth`` file in the new venv adds this venv's site-packages
    (``--system-site-packages`` would show the *base* Python's, not this venv's). So the
    ``pip install -r requirements.txt`` line finds the pinned packages already there (its
    hashes are checked only for what it downloads); the editable install of the release's
    ``kinlib`` is done for real. JupyterLab's line is run with ``--version`` for ``notebooks``
    (it would serve until stopped); then kinlib is imported from that venv and notebook 01
    runs headless in a kernel of that venv.
    """
    import sysconfig
    require((bundle / "requirements.txt").is_file(),
            f"{bundle / 'requirements.txt'}: the release has no locked requirements yet")
    release = shutil.copytree(bundle, tmp_path / "release", ignore=shutil.ignore_patterns("course-data"))
    commands = _plain_commands((release / "README.md").read_text(), "sh")
    tools = tmp_path / "bin"
    tools.mkdir()
    (tools / "python3").symlink_to(sys.executable)
    path = os.pathsep.join([str(tools)] + [folder for folder in os.environ["PATH"].split(os.pathsep)
                                           if folder and not os.path.exists(os.path.join(folder, "make"))])
    assert shutil.which("make", path=path) is None and shutil.which("python3", path=path)
    (tmp_path / "home").mkdir()
    env = {"PATH": path, "HOME": str(tmp_path / "home"), "LANG": "C.UTF-8", "MPLBACKEND": "Agg",
           "KINLIB_ANSWERS": str(tmp_path / "my-answers")}

    def run(arguments, cwd=release):
        done = subprocess.run(arguments, cwd=cwd, env=env, capture_output=True, text=True, timeout=900)
        assert done.returncode == 0, (arguments, done.stdout[-2000:], done.stderr[-3000:])
        return done.stdout

    *install, lab = [shlex.split(command) for command in commands]
    run(install[0])
    python = str(release / ".venv" / "bin" / "python")
    purelib = run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).strip()
    Path(purelib, "test-venv.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    for arguments in install[1:]:
        run(arguments)
    assert lab[-1] == "notebooks"
    assert run(lab[:-1] + ["--version"]).strip()[0].isdigit()
    imported = run([python, "-c", "import kinlib; print(kinlib.__file__)"], cwd=tmp_path).strip()
    assert imported == str(release / "kinlib" / "__init__.py")
    outputs = json.loads(run([python, "-c", RUN_WELCOME], cwd=release / "notebooks").splitlines()[-1])
    assert not any("error" in cell for cell in outputs), outputs
    printed = "".join(text for cell in outputs for text in cell)
    assert str(release / "kinlib") in printed and "numpy" in printed   # the set-up cell, in that venv
