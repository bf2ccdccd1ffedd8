"""The workbook's notebooks run to their end, blank (as released) and filled in (headless).

Each notebook runs as a student's "Run All" would: ``workbook_runs.student_copy``
makes the blank and the filled copy with nbgrader's own preprocessors, and the
eight notebooks run in order in one kernel per variant (``run_in_one_kernel``:
one kernel start, each notebook cleared of the last one's names), sharing a
my-answers folder as a student's do. The blank ones run without the course
rigs, the filled ones with them where this machine has them.

Then, for each notebook both ways: no cell raised; a check of an unwritten
function says so in one line; every view says what it misses in one line
per function; every pose demo opens on a bone that moves. And the sentences
of the text that name a bone, an angle or a number agree with what the code
next to them computes (issue 27). How long each Run All takes is
tests/benchmarks/bench_workbook.py's to measure, not a test's.
"""
import ast
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from conftest import COURSE_DATA, REPO, require
from kinlib.assignment._not_written import BONUS_NOTEBOOKS, NOTEBOOKS as FUNCTION_NOTEBOOKS
from kinlib.checks import not_written_line
from workbook_runs import VARIANTS, WORKBOOK, run_in_one_kernel, shown_json, student_copy

SOURCE = sorted((REPO / "notebooks" / "source").glob("*.ipynb"))
DEMO = REPO / "notebooks" / "demo" / "demo.ipynb"
NAMES = [path.stem for path in WORKBOOK]
HAVE_COURSE_DATA = (COURSE_DATA / "chimpanzee-hand.json").is_file()


def _same_both_ways(path: Path) -> bool:
    """A notebook with nothing to fill in (01) is the same blank and filled: it runs once."""
    return student_copy(path, "blank").cells == student_copy(path, "filled").cells


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """``runs(variant)`` -> ``{notebook: Run}``; each variant runs once, when first asked for."""
    done = {}

    def run(variant):
        if variant not in done:
            folder = tmp_path_factory.mktemp(variant)
            (folder / "my-answers").mkdir()
            (folder / "no-course-data").mkdir()
            course_data = COURSE_DATA if variant == "filled" and HAVE_COURSE_DATA else folder / "no-course-data"
            paths = [p for p in WORKBOOK if variant == "filled" or not _same_both_ways(p)]
            results = run_in_one_kernel(paths, variant, folder / "my-answers",
                                        {"KINLIB_COURSE_DATA": str(course_data)})
            done[variant] = {r.name: r for r in results}
            done[variant]["course data"] = course_data
        return done[variant]

    return run


def _run(runs, name, variant):
    """The run of notebook ``name``; a notebook the same both ways has its filled run."""
    found = runs(variant).get(name)
    return found if found is not None else runs("filled")[name]


def _grade_id(cell) -> str:
    return cell.metadata.get("nbgrader", {}).get("grade_id", "")


# ---- what there is -----------------------------------------------------------------------------

def test_there_is_a_workbook_of_seven_notebooks_and_the_bonus():
    assert [p.stem[:2] for p in SOURCE] == ["01", "02", "03", "04", "05", "06", "07"]
    assert [p.stem[:2] for p in WORKBOOK] == ["01", "02", "03", "04", "05", "06", "07", "08"]


def test_committed_notebooks_are_built_from_their_text_sources():
    result = subprocess.run([sys.executable, str(REPO / "notebooks" / "build.py"), "--check"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


def test_the_blank_copy_is_the_release_and_the_filled_one_has_the_answers():
    """What the runs below run: answer cells as nbgrader releases them, or with the answers;
    the grader's hidden cases in neither."""
    path = REPO / "notebooks" / "source" / "03-forward-kinematics.ipynb"
    for variant in VARIANTS:
        cells = {_grade_id(c): c.source for c in student_copy(path, variant).cells}
        assert "points(" not in cells["tests-forward_kinematics"]
        blank = "raise NotImplementedError()" in cells["answer-forward_kinematics"]
        assert blank == (variant == "blank") and "@student" in cells["answer-forward_kinematics"]


# ---- Run All reaches the end, blank and filled -----------------------------------------------

@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("name", NAMES)
def test_each_notebook_runs_to_its_end(name, variant, runs):
    run = _run(runs, name, variant)
    assert run.errors == []
    code = [c for c in run.cells if c.cell_type == "code"]
    assert code and all(c.execution_count is not None for c in code)
    assert not any("Traceback" in o.get("text", "") for c in code for o in c.get("outputs", []))
    print(f"{name} ({variant}): {run.seconds:.1f} s in a shared kernel")


@pytest.mark.parametrize("name", [n for n in NAMES if n[:2] != "01"])
def test_a_check_of_an_unwritten_function_says_so_in_one_line(name, runs):
    run = _run(runs, name, "blank")
    checks = [k for k, c in enumerate(run.cells) if _grade_id(c).startswith("check-")]
    assert checks
    for k in checks:
        function = _grade_id(run.cells[k])[len("check-"):]
        assert run.printed(k) == not_written_line(function) + "\n"


VIEW_LINE = re.compile(r"^(?P<name>\w+) is not written yet: fill it in in notebooks/\S+\.ipynb( — .+)?$")


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("name", NAMES)
def test_every_view_says_in_one_line_per_function_what_it_misses(name, variant, runs):
    """Blank, a view names the unwritten function and shows what it can; filled in, it
    may only miss the functions of later notebooks (linear blend skinning in notebook 03)."""
    run = _run(runs, name, variant)
    later = {f for f, nb in {**FUNCTION_NOTEBOOKS, **BONUS_NOTEBOOKS}.items() if Path(nb).stem > name}
    for shown in run.shown.values():
        for key in ("message", "player_message"):
            lines = [line for line in shown.get(key, "").splitlines() if line]
            assert len(lines) == len(set(lines)), shown
            for line in lines:
                match = VIEW_LINE.match(line)
                assert match is not None, (line, shown)
                if variant == "filled":
                    assert match["name"] in later, (line, shown)


@pytest.mark.parametrize("variant", VARIANTS)
def test_every_pose_demo_opens_on_a_bone_that_moves(variant, runs):
    """Issue 27, spot 3: 03's robot arm opened on bone 0, whose angles are all fixed. Each
    demo now opens on a bone that bends (a twist alone may move nothing one sees: the arm's
    turntable spins the upright arm about itself); tests/kinlib/test_views.py checks that moving
    it moves the rig."""
    poses = [shown for name in NAMES for shown in _run(runs, name, variant).shown.values()
             if shown.get("kind") == "pose"]
    assert len(poses) >= 6
    for shown in poses:
        assert shown["movable"][1], shown


# ---- the text agrees with the code beside it --------------------------------------------------

NAMED = re.compile(r"bone \d+|θ\d|\d+(?:\.\d+)? ?%")


def _next_code(cells, k) -> int:
    return next(j for j in range(k + 1, len(cells)) if cells[j].cell_type == "code")


def test_a_bone_angle_or_percentage_the_text_names_is_printed_by_the_code_after_it(runs):
    """The text may name "bone 5", "θ2" or "96.7 %" only where the next code cell prints it,
    from the variables of its plot or demo: an edit of either side then shows here."""
    checked = 0
    for name in NAMES:
        run = runs("filled")[name]
        for k, cell in enumerate(run.cells):
            if cell.cell_type != "markdown" or _grade_id(cell):
                continue
            for named in NAMED.findall(cell.source):
                assert named in run.printed(_next_code(run.cells, k)), (name, k, named)
                checked += 1
    assert checked >= 2


def _cell_printing(run, pattern):
    return next(k for k, c in enumerate(run.cells) if c.cell_type == "code" and re.search(pattern, run.printed(k)))


def test_the_plotted_curve_is_the_wrist_bend_the_text_names(runs):
    """Issue 27, spot 4: the text said "wrist (bone 5) ... bend" while the plot showed bone 1, θ1."""
    from kinlib.read_rig import read_bone_names
    from kinlib.views.pose_sliders import ANGLE_NAMES

    names = {rig: read_bone_names(REPO / "data" / f"{rig}.json") for rig in ("robot-arm", "hand")}

    run = runs("filled")["04-keyframes"]
    k = _cell_printing(run, r"^plotted: bone \d+, θ\d")
    bone, angle, low, high = re.match(r"plotted: bone (\d+), θ(\d), \d+ keys from (\S+)° to (\S+)°",
                                      run.printed(k)).groups()
    text = run.cells[k - 1].source
    assert "wrist" in names["robot-arm"][int(bone)] and "wrist" in text
    assert ANGLE_NAMES[int(angle) - 1].endswith("bend") and "bends" in text
    assert float(low) < float(high)                     # the angle moves over its keys
    assert "plt.ylabel(f\"bone {bone}, θ{angle + 1}" in run.cells[k].source   # the plot's own label
    edited = _cell_printing(run, r"^bone \d+, θ2 at t = ")
    finger = int(re.match(r"bone (\d+)", run.printed(edited)).group(1))
    assert names["hand"][finger].startswith("thumb") and "thumb" in run.cells[edited - 1].source


def test_the_twist_demo_opens_on_the_twisted_bone_of_the_volume_measurement(runs):
    """Issue 27, spot 3: 05's 3D view opened on bone 0 while the text said to turn bone 8."""
    run = runs("filled")["05-skinning"]
    measured = _cell_printing(run, r"the tail of bone \d+")
    bone = int(re.search(r"the tail of bone (\d+)", run.printed(measured)).group(1))
    demo = _cell_printing(run, r"^bone \d+, twisted by θ1 = 180°")
    [shown] = run.demos_of(demo)
    assert shown["bone"] == bone and shown["angles"][0] == 180.0 and shown["movable"][0], shown_json(run)
    assert f"bone {bone}, twisted" in run.printed(demo)


def test_the_skinning_text_agrees_with_the_volume_and_the_pinch_it_computes(runs):
    """Issue 27, spot 6: the text said the joint "collapses" while linear blending kept
    96.7 % of the volume. Now it says what the numbers printed above it say."""
    run = runs("filled")["05-skinning"]
    k = _cell_printing(run, r"^at 180°: linear blend keeps")
    printed = run.printed(k)
    kept_lbs, kept_dqs = map(float, re.search(r"keeps (\S+) % of the volume, dual quaternions (\S+) %",
                                               printed).groups())
    thinnest, where = map(float, re.search(r"thinnest skin: (\S+) % of its rest thickness, (\S+) cm",
                                           printed).groups())
    dqs_thinnest = float(re.search(r"dual quaternions' thinnest: (\S+) %", printed).group(1))
    text = run.cells[k + 1].source
    assert "hardly drops" in text and kept_lbs > 90 and kept_dqs > 99      # "the whole volume hardly drops"
    assert "pinch at the joint" in text and thinnest < 5 and abs(where) < 4   # cm from the joint
    assert "not a collapse" in text and "as thick as at rest" in text and dqs_thinnest > 99
    every_text = " ".join(c.source for c in run.cells if c.cell_type == "markdown")
    assert "collapses" not in every_text


def test_without_the_course_rigs_notebook_05_says_where_it_looked_and_what_to_set(runs):
    """Issue 27, spot 7."""
    run = _run(runs, "05-skinning", "blank")
    printed = run.printed(_cell_printing(run, r"chimpanzee-hand"))
    first, second = printed.splitlines()[:2]
    assert str(runs("blank")["course data"]) in first and "set KINLIB_COURSE_DATA" in first
    assert second.startswith("hand-without-weights.json:")


def test_with_the_course_rigs_notebook_05_says_where_it_found_them(runs):
    require(HAVE_COURSE_DATA, f"course rigs not found in {COURSE_DATA} (set KINLIB_COURSE_DATA)")
    run = runs("filled")["05-skinning"]
    printed = run.printed(_cell_printing(run, r"chimpanzee-hand"))
    assert printed.startswith("chimpanzee-hand.json:") and f"from {COURSE_DATA};" in printed
    assert "set KINLIB_COURSE_DATA" in printed


# ---- every question has an answer cell ----------------------------------------------------------

QUOTED = re.compile(r'"[^"\n]*"|“[^”]*”|`[^`]*`|\$[^$]*\$')


@pytest.mark.parametrize("path", WORKBOOK, ids=NAMES)
def test_every_question_the_text_asks_has_an_answer_cell(path):
    """Issue 27, spot 8: a question outside the question cells has nowhere to be answered."""
    cells = nbformat.read(path, as_version=4).cells
    for cell in cells:
        if cell.cell_type == "markdown" and not _grade_id(cell):
            asked = [s for s in re.split(r"(?<=[.!?])\s+", QUOTED.sub("", cell.source)) if s.endswith("?")]
            assert asked == [], (path.name, asked)
    questions = [c for c in cells if _grade_id(c).endswith("-question")]
    for question in questions:
        answer = cells[cells.index(question) + 1]
        assert _grade_id(answer) == _grade_id(question)[:-len("-question")]
        assert answer.metadata["nbgrader"]["grade"] and answer.metadata["nbgrader"]["points"] > 0
    if path.parent.name == "bonus":
        assert len(questions) == 2
        assert all(_grade_id(q).startswith("bonus-") and q.source.startswith("**Bonus question (")
                   for q in questions)


def test_the_bonus_model_answers_agree_with_the_race(runs):
    """What the model answers of 08 say about the race is what the race prints."""
    run = runs("filled")["08-beyond-gradient-descent"]
    k = _cell_printing(run, r"Gauss-Newton +E = ")
    result = {}
    for line in run.printed(k).splitlines():
        scene, method = line[:24].strip(), line[25:45].strip()
        energy, optimum = map(float, re.search(r"E = (\S+) after .* \(optimum (\S+)\)", line).groups())
        below = re.search(r"E < 1e-10 from iteration (\d+)", line)
        result[scene, method] = energy, optimum, int(below.group(1)) if below else None
    assert len(result) == 12
    for method in ("Gauss-Newton", "Levenberg-Marquardt"):       # "after a handful of iterations"
        assert result["desk-lamp-reachable", method][2] <= 10
    assert result["desk-lamp-reachable", "gradient descent"][2] is None     # "not within the race's"
    assert all(result["hand-reachable", m][2] is None for m in ("gradient descent", "Gauss-Newton",
                                                                  "Levenberg-Marquardt"))
    above = [key for key, (energy, optimum, _) in result.items()
             if "unreachable" in key[0] and energy > 1.01 * optimum]
    assert above, result                                          # "it shows on the unreachable scenes"


# ---- the lecturer's demo, and every notebook's hygiene ----------------------------------------

def test_the_lecturers_demo_runs_without_errors(tmp_path, monkeypatch):
    monkeypatch.setenv("KINLIB_ANSWERS", str(tmp_path / "my-answers"))
    monkeypatch.setenv("PYTHONPATH", str(REPO))      # this checkout's kinlib in the kernel
    notebook = nbformat.read(DEMO, as_version=4)
    NotebookClient(notebook, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    errors = [o for c in notebook.cells if c.cell_type == "code"
              for o in c.get("outputs", []) if o.output_type == "error"]
    assert errors == []


@pytest.mark.parametrize("path", WORKBOOK + [DEMO], ids=NAMES + [DEMO.stem])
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
