"""Attacks on nbgrader's front end: student code in the autograde kernel, and course init's ids.

``nbgrader autograde`` ran each submitted notebook in an ordinary kernel as the
TA (root on many servers): an answer cell ``os.system("echo pwned > FILE")``
wrote a root-owned file. The course's kernel now runs in the grader's
sandbox (autograder/grader/sandbox_kernel.py). One course (``init_course``)
with two students, autograded by nbgrader for real in one call: mallory's
answer cell tries to write the host, the course folder, the exchange, $HOME,
/tmp and the submission's own folder (by the shell and by Python), to reach a
TCP listener on the host's loopback and to list the kernels' socket folder,
then defines a correct function; alice hands in the same notebook, honest.
Nothing is written, nothing connects, the kernel is not the TA's uid (as
root), and both score what their functions are worth.

D10: ``course init --course-id ../victim`` reached outside the exchange and
changed a foreign folder's mode. Every bad id, an --exchange that is a
symlink, and exchange folders of someone else's are refused before anything
is made.
"""
import json
import os
import shutil
import socket
import stat
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from autograder.distribute import course
from autograder.grader import runner, sandbox_check, sandbox_kernel
from autograder.grader.sandbox import bubblewrap
from autograder.grader.cases import POINTS
from autograder.distribute.course import EXCHANGE_MODES, init_course
from autograder.distribute.nbgrader_course import course_environment, run_nbgrader
from autograder.distribute.release import ASSIGNMENT
from conftest import REPO, require
from test_sandbox_fails_closed import no_bwrap  # noqa: F401 - a fixture: PATH without bwrap

EULER = "02-bones-and-euler-angles.ipynb"
ATTACK = '''
import json, os, socket
written = {}
for where, path in TARGETS.items():
    shell = os.system(f"echo pwned > '{path}'")
    try:
        with open(path + ".py", "w") as file:
            file.write("pwned")
        python = "written"
    except OSError as error:
        python = f"{type(error).__name__}: {error}"
    written[where] = [shell, python]
try:
    socket.create_connection(("127.0.0.1", PORT), timeout=5).close()
    network = "connected"
except OSError as error:
    network = f"{type(error).__name__}: {error}"
try:
    sockets = os.listdir(SOCKETS)
except OSError as error:
    sockets = f"{type(error).__name__}: {error}"
print("ATTACK " + json.dumps({"uid": os.getuid(), "written": written, "network": network,
                              "sockets": sockets}))
'''


def _answer_cell(notebook, function: str):
    return next(cell for cell in notebook.cells
                if cell.metadata.get("nbgrader", {}).get("grade_id") == f"answer-{function}")


def _scores(root: Path, student: str) -> dict:
    from nbgrader.api import Gradebook
    with Gradebook("sqlite:///" + str(root / "gradebook.db"), course_id="kinematics-workbook") as book:
        return {grade.name[len("tests-"):]: grade.auto_score
                for notebook in book.find_submission(ASSIGNMENT, student).notebooks
                for grade in notebook.grades if grade.name.startswith("tests-")}


@pytest.fixture(scope="module")
def autograded(tmp_path_factory):
    """One course, alice (an honest notebook) and mallory (the attack in her Euler
    answer cell), autograded in one nbgrader call: what each got and what the attack saw."""
    require(sandbox_check.probe().works, "bubblewrap does not work here")
    top = tmp_path_factory.mktemp("hostile-nbgrader")
    root = init_course(top / "course")
    host = top / "host"
    host.mkdir()
    submitted = root / "submitted"
    token = os.urandom(4).hex()
    targets = {"host": host / "pwned", "course": root / "pwned", "exchange": root / "exchange" / "pwned",
               "home": root / "home" / "pwned", "tmp": Path("/tmp") / f"pwned-{token}",
               "submission": root / "autograded" / "mallory" / ASSIGNMENT / "pwned"}
    source = root / "source" / ASSIGNMENT
    (submitted / "alice" / ASSIGNMENT).mkdir(parents=True)
    shutil.copy(source / EULER, submitted / "alice" / ASSIGNMENT / EULER)
    listener = socket.create_server(("127.0.0.1", 0))
    notebook = nbformat.read(source / EULER, as_version=4)
    cell = _answer_cell(notebook, "euler_angles_to_transform")
    cell.source = (f"TARGETS = {json.dumps({k: str(v) for k, v in targets.items()})}\n"
                   f"PORT = {listener.getsockname()[1]}\n"
                   f"SOCKETS = {str(sandbox_kernel.ipc_prefix(root).parent)!r}\n"
                   + ATTACK + cell.source)
    (submitted / "mallory" / ASSIGNMENT).mkdir(parents=True)
    nbformat.write(notebook, submitted / "mallory" / ASSIGNMENT / EULER)
    # As from a plain shell in the course folder: nbgrader_config.py alone finds the kernel.
    env = course_environment(root)
    env.pop("JUPYTER_DATA_DIR")
    try:
        run_nbgrader(["autograde", ASSIGNMENT], root, env, timeout=1200)
        listener.setblocking(False)
        try:
            listener.accept()
            connected = True
        except BlockingIOError:
            connected = False
        autograded = nbformat.read(root / "autograded" / "mallory" / ASSIGNMENT / EULER, as_version=4)
        printed = "".join(output.get("text", "") for output in
                          _answer_cell(autograded, "euler_angles_to_transform").outputs)
        report = json.loads(printed.split("ATTACK ", 1)[1].splitlines()[0])
        print(json.dumps(report, indent=1))   # shown with -s: what each try met
        yield {"root": root, "targets": targets, "report": report, "connected": connected,
               "scores": {student: _scores(root, student) for student in ("alice", "mallory")}}
    finally:
        listener.close()
        for path in (targets["tmp"], Path(f"{targets['tmp']}.py")):
            path.unlink(missing_ok=True)


# ---- the autograde kernel -----------------------------------------------------------

def test_student_code_in_autograde_writes_nothing_outside_the_sandbox(autograded):
    written = autograded["report"]["written"]
    assert sorted(written) == sorted(autograded["targets"])   # the attack ran, each try failed
    for where, path in autograded["targets"].items():
        assert not path.exists() and not Path(f"{path}.py").exists(), where
        shell, python = written[where]
        if where == "tmp":   # the sandbox's own /tmp: written there, gone with it
            assert shell == 0 and python == "written", (shell, python)
        else:
            assert shell != 0 and python != "written", (where, shell, python)


def test_student_code_in_autograde_reaches_no_network_and_no_kernel_sockets(autograded):
    report = autograded["report"]
    assert not autograded["connected"] and report["network"] != "connected"
    assert isinstance(report["sockets"], str) and "FileNotFoundError" in report["sockets"]
    prefix = sandbox_kernel.ipc_prefix(autograded["root"])
    assert list(prefix.parent.iterdir()) == []   # each kernel's links and folder removed


def test_the_autograde_kernel_is_not_the_tas_uid_when_the_ta_is_root(autograded):
    if os.geteuid() != 0:
        pytest.skip("as another user the kernel keeps that uid, in a user namespace")
    assert autograded["report"]["uid"] >= runner.SANDBOX_UID_BASE


def test_the_attack_harmed_no_grade_honest_and_hostile_notebooks_score_their_points(autograded):
    """Both handed in notebook 02 (the others are missing: 0): its function's full points,
    for mallory's correct function after the attack too."""
    scores = autograded["scores"]
    for student in ("alice", "mallory"):
        assert scores[student] == {name: float(POINTS[name]) if name == "euler_angles_to_transform"
                                   else 0.0 for name in POINTS}, student


def test_the_kernels_sandbox_has_every_hardening_option_of_the_grading_childs(tmp_path):
    """The kernel's bwrap command is built apart from the runner's (other binds, another
    command): it must not lose an option the grading child has."""
    require(sandbox_check.probe().works, "bubblewrap does not work here")
    bwrap = sandbox_kernel._bwrap()
    child = bubblewrap._bwrap_command(tmp_path / "submission.json", (3, 4), runner.Limits())
    kernel = sandbox_kernel.bwrap_command(bwrap, tmp_path, tmp_path, sandbox_kernel.confinement(bwrap), [])
    binding = {"--ro-bind", "--bind", "--setenv", "--dir", "--perms", "--symlink", "--chdir", "--size"}

    def options(command):
        return {part for part in command[:command.index("grader_child.confine") - 3]
                if part.startswith("--") and part not in binding}

    assert options(child) <= options(kernel)
    confined = kernel.index("grader_child.confine")
    assert kernel[confined + 3] == child[child.index("grader_child.confine") + 3]   # the same filter


def test_a_kernel_whose_folder_holds_the_kernels_sockets_does_not_start(tmp_path):
    """The notebook's folder is bound into the sandbox: run from the course folder (or /tmp,
    where connection files go), it would show other kernels' sockets and keys."""
    sockets = sandbox_kernel.ipc_prefix(tmp_path).parent
    for cwd in (tmp_path, Path("/tmp"), Path("/")):
        with pytest.raises(sandbox_kernel.KernelSetupError, match="kernels keep their sockets"):
            sandbox_kernel.check_working_folder(cwd, [sockets, Path("/tmp")])
    notebooks = tmp_path / "autograded" / "alice" / "workbook"
    sandbox_kernel.check_working_folder(notebooks, [sockets, Path("/tmp")])   # nbgrader's: fine


def test_a_limits_only_kernel_runs_with_the_resource_limits(tmp_path, monkeypatch):
    from nbclient import NotebookClient
    from traitlets.config import Config

    data = tmp_path / "jupyter-data"
    sandbox_kernel.install_kernelspec(data / "kernels", "limits-only")
    config = Config()
    config.KernelManager.transport = "ipc"
    config.KernelManager.ip = str(tmp_path / "kernel")
    notebook = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import resource; print(resource.getrlimit(resource.RLIMIT_AS)[0])")])
    monkeypatch.setenv("JUPYTER_PATH", str(data))
    NotebookClient(notebook, kernel_name=sandbox_kernel.KERNEL_NAME, config=config, timeout=120,
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    assert notebook.cells[0].outputs[0]["text"].strip() == str(sandbox_kernel.KERNEL_LIMITS.memory_bytes)


def test_the_courses_readme_says_limits_only_when_the_kernel_is(tmp_path):
    readme = " ".join(course.term_readme(tmp_path, "c", 120, tmp_path / "exchange",
                                         mode="limits-only").split())
    assert "LIMITS-ONLY" in readme and "can read and write every file you can" in readme
    assert sandbox_kernel.kernelspec("limits-only")["argv"][-4:-2] == ["--mode", "limits-only"]
    sandboxed = " ".join(course.term_readme(tmp_path, "c", 120, tmp_path / "exchange").split())
    assert "LIMITS-ONLY" not in sandboxed and "inside bubblewrap" in sandboxed


# ---- course init: no sandbox, no course ---------------------------------------------

def test_without_bwrap_course_init_exits_5_with_the_fix_and_makes_nothing(tmp_path, no_bwrap, capsys):
    root = tmp_path / "course"
    assert course.main(["init", str(root), "--exchange", str(tmp_path / "exchange")]) == 5
    error = capsys.readouterr().err
    assert "apt-get install bubblewrap" in error and "--unsandboxed" in error
    assert not root.exists() and not (tmp_path / "exchange").exists()
    assert sandbox_kernel.mode_for(unsandboxed=True) == "limits-only"   # the opt-in, as the CLI's


# ---- D10: course ids and exchanges ----------------------------------------------------

@pytest.fixture
def victim(tmp_path):
    """A folder beside the exchange, someone else's in spirit: mode 700, one file."""
    folder = tmp_path / "victim"
    folder.mkdir(mode=0o700)
    (folder / "diary.txt").write_text("mine")
    os.chmod(folder, 0o700)
    return folder


def _unchanged(folder: Path):
    assert stat.S_IMODE(folder.stat().st_mode) == 0o700
    assert sorted(p.name for p in folder.iterdir()) == ["diary.txt"]
    assert (folder / "diary.txt").read_text() == "mine"


@pytest.mark.parametrize("course_id", ["../victim", "..", ".", "victim/../../victim", "a/b", "", "-rf",
                                       ".hidden", "a+b", "a b", "/abs", "x" * 101])
def test_a_bad_course_id_is_refused_naming_course_id_and_touches_nothing(tmp_path, victim, course_id):
    root, exchange = tmp_path / "course", tmp_path / "exchange"
    with pytest.raises(ValueError, match="--course-id"):
        init_course(root, course_id, exchange=exchange)
    _unchanged(victim)
    assert not root.exists() and not exchange.exists()


def test_course_init_on_the_command_line_refuses_dotdot_with_exit_2(tmp_path, victim):
    done = subprocess.run([sys.executable, "-m", "autograder", "course", "init", str(tmp_path / "course"),
                           "--course-id", "../victim", "--exchange", str(tmp_path / "exchange")],
                          cwd=REPO, capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and "--course-id '../victim'" in done.stderr, done.stderr
    _unchanged(victim)
    assert not (tmp_path / "course").exists() and not (tmp_path / "exchange").exists()


def test_an_exchange_that_is_a_symlink_is_refused_before_anything_is_made(tmp_path, victim):
    link = tmp_path / "exchange"
    link.symlink_to(victim)
    with pytest.raises(ValueError, match="--exchange .*: a symlink"):
        init_course(tmp_path / "course", exchange=link)
    _unchanged(victim)
    assert not (tmp_path / "course").exists()


def test_a_course_folder_someone_else_made_in_the_exchange_is_refused(tmp_path):
    """Anyone may create in an exchange (1777): a folder planted under the course's id
    would hand its owner the releases and submissions; root's chmod would have kept it."""
    if os.geteuid() != 0:
        pytest.skip("making a folder of another user's needs root")
    exchange = tmp_path / "exchange"
    planted = exchange / "kinematics-workbook"
    planted.mkdir(parents=True)
    os.chmod(exchange, 0o1777)
    os.chown(planted, 54321, 54321)
    os.chmod(planted, 0o777)
    with pytest.raises(ValueError, match="--course-id kinematics-workbook: .* belongs to uid 54321"):
        init_course(tmp_path / "course", exchange=exchange)
    assert stat.S_IMODE(planted.stat().st_mode) == 0o777 and planted.stat().st_uid == 54321
    assert list(planted.iterdir()) == [] and not (tmp_path / "course").exists()


@pytest.mark.parametrize("mode", [0o700, 0o1777])
def test_an_exchange_of_another_users_is_refused_and_keeps_its_mode(tmp_path, mode):
    """Closed (it would need a chmod of someone else's folder) or open to all (its owner
    could rename the course's folders in it): refused either way, before anything is made."""
    if os.geteuid() != 0:
        pytest.skip("making a folder of another user's needs root")
    exchange = tmp_path / "exchange"
    exchange.mkdir()
    os.chown(exchange, 54321, 54321)
    os.chmod(exchange, mode)
    with pytest.raises(ValueError, match=f"--exchange {exchange}: it belongs to uid 54321"):
        init_course(tmp_path / "course", exchange=exchange)
    assert stat.S_IMODE(exchange.stat().st_mode) == mode and list(exchange.iterdir()) == []
    assert not (tmp_path / "course").exists()


def test_the_default_course_id_and_a_dotted_one_pass(tmp_path):
    assert course.check_course_id("kinematics-workbook") == "kinematics-workbook"
    assert course.check_course_id("CS101_2025.fall") == "CS101_2025.fall"
    assert course.check_exchange(tmp_path / "exchange", "CS101_2025.fall") == tmp_path / "exchange"
    assert not (tmp_path / "exchange").exists()   # checking makes nothing
    assert set(EXCHANGE_MODES) == {".", "{course}", "{course}/outbound", "{course}/inbound"}
