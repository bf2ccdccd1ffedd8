"""No working sandbox, no grade; limits-only only when asked; errors that say why (issue 23).

The CLI runs in a new process with PATH holding no bwrap, or a fake bwrap
that refuses as bubblewrap does under Ubuntu 24.04's AppArmor rule: it must
exit NO_SANDBOX (5) with the reason and nothing graded. With --unsandboxed
(or KIN_SANDBOX=limits-only) it grades, and the table, results.json and
Gradescope's output say limits-only. A reference that cannot load in the
child is reported with the child's stderr and its cause, exit 4, not
"the machine was too busy" (3).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import autograder.grader.runner as runner
from autograder.grader.sandbox import bubblewrap as bwrap   # the probed bwrap (_BWRAP) lives there
from autograder.grader import budgets, cli, sandbox_check
from autograder.grader.sandbox import probe as sandbox_probe
from autograder.distribute.gradescope import build
from autograder.grader.grade import grade_submission
from conftest import REPO, require
from reference_submission import write_reference_submission

REFUSAL = "bwrap: setting up uid map: Permission denied"


@pytest.fixture
def no_bwrap(tmp_path, monkeypatch):
    """A PATH with no bwrap on it, no opt-in; the runner probes again."""
    empty = tmp_path / "bin without bwrap"
    empty.mkdir()
    monkeypatch.setenv("PATH", str(empty))
    monkeypatch.delenv("KIN_SANDBOX", raising=False)
    monkeypatch.setattr(bwrap, "_BWRAP", "unknown")
    return os.environ.copy()


@pytest.fixture
def refusing_bwrap(tmp_path, monkeypatch):
    """A PATH whose bwrap fails as a refused user namespace does (exit 1, its stderr)."""
    folder = tmp_path / "bin with a refusing bwrap"
    folder.mkdir()
    fake = folder / "bwrap"
    fake.write_text(f"#!/bin/sh\necho '{REFUSAL}' >&2\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{folder}:/usr/bin:/bin")
    monkeypatch.delenv("KIN_SANDBOX", raising=False)
    monkeypatch.setattr(bwrap, "_BWRAP", "unknown")
    return os.environ.copy()


def run_cli(env: dict, *args, cwd=REPO) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "autograder", "grade", *map(str, args)], cwd=cwd,
                          env=env, capture_output=True, text=True, timeout=900)


def assert_nothing_graded(out: Path):
    assert not out.exists() or not list(out.rglob("results.json")), list(out.rglob("*"))
    assert not (out / "grades.csv").exists()


def test_without_bwrap_the_cli_refuses_with_the_install_command_and_exit_5(tmp_path, no_bwrap):
    submission = write_reference_submission(tmp_path / "submission.py")
    done = run_cli(no_bwrap, submission, "--out", tmp_path / "grades")
    assert done.returncode == cli.NO_SANDBOX == 5, done.stderr
    assert "bubblewrap (bwrap) is not installed" in done.stderr
    assert "apt-get install bubblewrap" in done.stderr and "dnf install bubblewrap" in done.stderr
    assert "--unsandboxed" in done.stderr and "KIN_SANDBOX=limits-only" in done.stderr
    assert_nothing_graded(tmp_path / "grades")


def test_a_refusing_bwrap_is_reported_with_its_own_error_and_exit_5(tmp_path, refusing_bwrap):
    submission = write_reference_submission(tmp_path / "submission.py")
    done = run_cli(refusing_bwrap, submission, "--out", tmp_path / "grades")
    assert done.returncode == cli.NO_SANDBOX, done.stderr
    assert "is installed but could not make its sandbox" in done.stderr
    assert REFUSAL in done.stderr      # the probe's own stderr
    assert "--unsandboxed" in done.stderr
    assert_nothing_graded(tmp_path / "grades")


def test_grading_in_process_without_a_sandbox_raises_instead_of_grading(tmp_path, no_bwrap):
    submission = write_reference_submission(tmp_path / "submission.py")
    with pytest.raises(sandbox_check.SandboxUnavailable, match="not installed"):
        grade_submission(submission, functions=["euler_angles_to_transform"])


def test_the_refusal_names_the_apparmor_profile_when_apparmor_restricts_user_namespaces(monkeypatch):
    settings = {"/proc/sys/kernel/apparmor_restrict_unprivileged_userns": "1"}
    monkeypatch.setattr(sandbox_probe, "_read", settings.get)
    monkeypatch.setattr(sandbox_probe, "in_container", lambda: False)
    monkeypatch.setattr(os, "geteuid", lambda: 1000)
    text = sandbox_check.explain(sandbox_check.Probe("/usr/bin/bwrap", False, REFUSAL))
    assert REFUSAL in text and "kernel.apparmor_restrict_unprivileged_userns = 1" in text
    assert "profile bwrap /usr/bin/bwrap flags=(unconfined)" in text and "userns," in text
    assert "--unsandboxed" in text
    assert sandbox_check.causes(root=True) == []   # root needs no unprivileged user namespace


def test_the_refusal_names_the_sysctl_when_unprivileged_user_namespaces_are_off(monkeypatch):
    monkeypatch.setattr(sandbox_probe, "_read",
                        {"/proc/sys/kernel/unprivileged_userns_clone": "0"}.get)
    monkeypatch.setattr(sandbox_probe, "in_container", lambda: False)
    (cause,) = sandbox_check.causes(root=False)
    assert "sysctl -w kernel.unprivileged_userns_clone=1" in cause


def test_inside_a_container_the_refusal_says_what_the_container_needs(monkeypatch):
    monkeypatch.setattr(sandbox_probe, "_read", {}.get)
    monkeypatch.setattr(sandbox_probe, "in_container", lambda: True)
    (cause,) = sandbox_check.causes(root=True)
    assert "seccomp=unconfined" in cause and "SYS_ADMIN" in cause
    assert "gradescope.build --unsandboxed" in cause


def test_unsandboxed_grades_and_the_table_and_results_json_say_limits_only(tmp_path, refusing_bwrap):
    submission = write_reference_submission(tmp_path / "submission.py")
    out = tmp_path / "grades"
    done = run_cli(refusing_bwrap, submission, "--out", out, "--unsandboxed")
    assert done.returncode == 0, done.stderr[-3000:]
    assert sandbox_check.LIMITS_ONLY_NOTICE in done.stderr            # said before grading
    table = done.stdout.split("submission ", 1)
    assert sandbox_check.LIMITS_ONLY_NOTICE in table[0], done.stdout   # above the table
    results = json.loads((out / "submission" / "results.json").read_text())
    assert results["score"] == 100
    assert results["extra_data"]["limits_only"] is True
    assert results["output"].startswith(sandbox_check.LIMITS_ONLY_NOTICE)
    assert sandbox_check.LIMITS_ONLY_NOTICE in results["extra_data"]["sandbox"]


def test_the_environments_opt_in_grades_limits_only_and_says_so(tmp_path, no_bwrap, monkeypatch):
    monkeypatch.setenv("KIN_SANDBOX", "limits-only")
    submission = write_reference_submission(tmp_path / "submission.py")
    report = grade_submission(submission, functions=["euler_angles_to_transform"])
    assert report.limits_only and report.score == 8
    results = report.gradescope()
    assert results["output"].splitlines()[0].startswith(sandbox_check.LIMITS_ONLY_NOTICE)
    assert results["extra_data"]["limits_only"] is True


def test_a_bubblewrap_grade_does_not_claim_limits_only(tmp_path, monkeypatch):
    require(runner.bubblewrap_works(), "bubblewrap (bwrap) is not installed or does not work here")
    monkeypatch.delenv("KIN_SANDBOX", raising=False)
    report = grade_submission(write_reference_submission(tmp_path / "submission.py"),
                              functions=["euler_angles_to_transform"])
    assert not report.limits_only and report.score == 8
    assert sandbox_check.LIMITS_ONLY_NOTICE not in report.gradescope()["output"]


def test_help_lists_every_exit_code():
    text = cli.DESCRIPTION
    for code, words in ((0, "was graded"), (2, "bad arguments"), (3, "too busy"),
                        (4, "grader itself failed"), (5, "no sandbox")):
        assert f"  {code}  " in text and words in text, code


@pytest.mark.parametrize("busy, status", [(True, cli.NOT_GRADED), (False, cli.FAILED)])
def test_only_a_busy_machine_exits_3_when_the_budgets_cannot_be_measured(tmp_path, monkeypatch,
                                                                        capsys, busy, status):
    def fails(*args, **kwargs):
        raise budgets.CalibrationError("the reference of euler_angles_to_transform did not load",
                                       busy=busy)

    monkeypatch.setenv("KIN_SANDBOX", "limits-only")   # the check before grading passes
    monkeypatch.setattr(budgets, "budgets_for", fails)
    submission = write_reference_submission(tmp_path / "submission.py")
    assert cli.main(["grade", str(submission), "--out", str(tmp_path / "grades")]) == status
    said = capsys.readouterr().err
    assert ("too busy" in said) == busy and ("grader failed" in said) == (not busy), said


def _closed_venv(folder: Path) -> Path:
    """A venv whose bin/ only root may enter (mode 0700): the grader, root, runs its
    python; the child, a uid of its own, cannot. Its site-packages point at this run's."""
    import numpy
    site = Path(numpy.__file__).parents[1]
    base = Path(sys._base_executable).resolve()
    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    (folder / "bin").mkdir(parents=True)
    (folder / "bin" / "python").symlink_to(base)
    (folder / "pyvenv.cfg").write_text(f"home = {base.parent}\ninclude-system-site-packages = false\n")
    own_site = folder / "lib" / version / "site-packages"
    own_site.mkdir(parents=True)
    (own_site / "this-runs-packages.pth").write_text(f"{site}\n")
    os.chmod(folder / "bin", 0o700)
    return folder / "bin" / "python"


def test_a_python_the_child_cannot_run_is_named_with_exit_4_not_blamed_on_load(tmp_path, monkeypatch):
    require(runner.bubblewrap_works(), "bubblewrap (bwrap) is not installed or does not work here")
    require(os.geteuid() == 0, "the child has a uid of its own only when the grader is root")
    python = _closed_venv(tmp_path / "closed venv")
    submission = write_reference_submission(tmp_path / "submission.py")
    env = {k: v for k, v in os.environ.items() if k not in ("KIN_SANDBOX", "PYTHONPATH")}
    done = subprocess.run([str(python), "-m", "autograder", "grade", str(submission), "--out",
                           str(tmp_path / "grades")], cwd=REPO, env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == cli.FAILED, done.stderr[-3000:]
    assert f"permission denied: {python}" in done.stderr, done.stderr[-3000:]
    assert "the child's stderr" in done.stderr and "too busy" not in done.stderr
    assert_nothing_graded(tmp_path / "grades")


# ---- Gradescope -----------------------------------------------------------------------

def _gradescope_root(zip_path: Path, root: Path) -> Path:
    source = root / "source"
    with zipfile.ZipFile(zip_path) as archive:
        archive.extractall(source)
        for info in archive.infolist():   # extractall drops the modes
            os.chmod(source / info.filename, (info.external_attr >> 16) & 0o777)
    for name in ("submission", "results"):
        (root / name).mkdir()
    return root


def _run_autograder(root: Path, env: dict, submission_text: str) -> subprocess.CompletedProcess:
    (root / "submission" / "answers.py").write_text(submission_text)
    env = dict(env, GRADESCOPE_ROOT=str(root), PYTHON=sys.executable)
    env.pop("PYTHONPATH", None)
    env.pop("KINLIB_COURSE_DATA", None)
    return subprocess.run(["bash", str(root / "source" / "run_autograder")], env=env,
                          capture_output=True, text=True, timeout=900, cwd=root)


def test_gradescope_without_a_working_bwrap_records_no_score(tmp_path, refusing_bwrap, gradescope_zip):
    root = _gradescope_root(gradescope_zip, tmp_path / "autograder")
    from reference_submission import reference_submission_text
    done = _run_autograder(root, refusing_bwrap, reference_submission_text())
    assert done.returncode == 1, done.stdout + done.stderr
    assert "NOT GRADED" in done.stdout and "--unsandboxed" in done.stdout
    assert REFUSAL in done.stderr
    assert not (root / "results" / "results.json").exists()


def test_gradescope_zip_built_unsandboxed_grades_and_tells_the_student(tmp_path, refusing_bwrap):
    zip_path = build.build(tmp_path / "build", unsandboxed=True)
    with zipfile.ZipFile(zip_path) as archive:
        assert archive.read(build.SANDBOX_FILE) == b"limits-only\n"
    root = _gradescope_root(zip_path, tmp_path / "autograder")
    from reference_submission import reference_submission_text
    done = _run_autograder(root, refusing_bwrap, reference_submission_text())
    assert done.returncode == 0, done.stdout + done.stderr
    results = json.loads((root / "results" / "results.json").read_text())
    assert results["score"] == 100 and results["visibility"] == "visible"
    assert results["output"].startswith(sandbox_check.LIMITS_ONLY_NOTICE)
