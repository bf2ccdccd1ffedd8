"""A batch confines every failure to its own submission (autograder/grader/batch.py, cli.py)."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from autograder.grader.batch import BatchLock, output_names, write_atomically
from conftest import REPO
from reference_submission import write_reference_submission


def test_output_names_are_unique_safe_and_independent_of_the_order(tmp_path):
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "dup.py").write_text("")
    for name in ("dup-2.py", "...py", "grades.csv.py", "a b.py", "a_b.py"):
        (tmp_path / name).write_text("")
    paths = [tmp_path / p for p in ("a/dup.py", "b/dup.py", "dup-2.py", "...py", "grades.csv.py",
                                    "a b.py", "a_b.py")]
    names = output_names(paths)
    assert names == ["a-dup", "b-dup", "dup-2", "submission", "grades_csv", "a_b", "a_b-2"]
    assert output_names(paths[::-1]) == names[::-1]
    assert all("/" not in n and not n.startswith(".") for n in names)


def test_students_are_named_by_their_folder(tmp_path):
    paths = []
    for student in ("alice", "bob"):
        (tmp_path / "submitted" / student / "workbook").mkdir(parents=True)
        paths.append(tmp_path / "submitted" / student)
    assert output_names(paths, by_student=True) == ["alice", "bob"]


def test_one_grader_at_a_time_per_out_folder(tmp_path):
    with BatchLock(tmp_path):
        with pytest.raises(BlockingIOError):
            with BatchLock(tmp_path):
                pass
    with BatchLock(tmp_path):   # free again
        pass


def test_an_atomic_write_leaves_the_old_file_or_the_new_one(tmp_path):
    path = tmp_path / "grades.csv"
    write_atomically(path, "old\n")
    with pytest.raises(TypeError):   # fails half way: nothing of it stays
        write_atomically(path, None)
    assert path.read_text() == "old\n" and [p.name for p in tmp_path.iterdir()] == ["grades.csv"]
    write_atomically(path, "new\n")
    assert path.read_text() == "new\n"


# ---- the CLI on a batch -------------------------------------------------------------

ONE_FUNCTION = ("import numpy as np\n\ndef euler_angles_to_transform(xzx):\n"
                "    raise ValueError('wrong on purpose')\n")


def _cli(*args, **popen):
    return subprocess.Popen([sys.executable, "-m", "autograder", "grade", *map(str, args)], cwd=REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **popen)


def _rows(out: Path) -> dict:
    import csv
    with open(out / "grades.csv", newline="") as file:
        return {row["submission"]: row for row in csv.DictReader(file)}


def test_hostile_names_and_unreadable_notebooks_each_get_their_own_results(tmp_path):
    subs = tmp_path / "subs"
    for folder in ("a", "b"):
        (subs / folder).mkdir(parents=True)
        (subs / folder / "dup.py").write_text(ONE_FUNCTION)
    (subs / "dup-2.py").write_text("")
    (subs / "...py").write_text(ONE_FUNCTION)
    (subs / "grades.csv.py").write_text(ONE_FUNCTION)
    (subs / "nested.ipynb").write_text("[" * 100_000)
    (subs / "cells.ipynb").write_text(json.dumps({"cells": 5}))
    (subs / "minus.ipynb").write_text(json.dumps({"cells": [{"cell_type": "code", "metadata": {},
                                                             "source": "-" * 200_000}]}))
    out = tmp_path / "out"
    paths = sorted(p for p in subs.rglob("*") if p.is_file())
    done = _cli(*paths, "--out", out, "--workers", "2", "--quiet")
    stdout, stderr = done.communicate(timeout=1800)
    assert done.returncode == 0, stderr
    rows = _rows(out)
    assert sorted(rows) == ["a-dup", "b-dup", "cells", "dup-2", "grades_csv", "minus", "nested", "submission"]
    assert {name: row["source"] for name, row in rows.items()} == {
        name: str(path.resolve()) for name, path in zip(
            ["submission", "a-dup", "b-dup", "cells", "dup-2", "grades_csv", "minus", "nested"], paths)}
    assert all(float(row["automatic_score"]) == 0 for row in rows.values())
    assert sorted(p.name for p in out.iterdir()) == sorted([*rows, ".lock", "grades.csv"])
    assert not (tmp_path / "results.json").exists()
    said = json.loads((out / "nested" / "results.json").read_text())["output"]
    assert "nested.ipynb: not a readable notebook" in said


def test_a_killed_batch_resumes_and_grades_each_submission_exactly_once(tmp_path):
    subs = tmp_path / "subs"
    subs.mkdir()
    for k in range(5):
        (subs / f"student{k}.py").write_text(ONE_FUNCTION)
    out = tmp_path / "out"
    first = _cli(*sorted(subs.iterdir()), "--out", out, "--workers", "2", "--quiet", start_new_session=True)
    try:
        deadline = time.monotonic() + 1500   # a hang guard only: we wait for a state
        while len(list(out.glob("*/results.json"))) < 2:
            assert first.poll() is None, first.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.2)
    finally:
        os.kill(first.pid, signal.SIGKILL)   # the grader only: its workers must follow it
        first.wait()
    graded_before = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("*/results.json")}
    assert 2 <= len(graded_before) < 5
    deadline = time.monotonic() + 60
    while _processes_in_group(first.pid):   # the workers die with the grader (PR_SET_PDEATHSIG)
        assert time.monotonic() < deadline, _processes_in_group(first.pid)
        time.sleep(0.2)
    again = _cli(*sorted(subs.iterdir()), "--out", out, "--workers", "2", "--resume")
    stdout, stderr = again.communicate(timeout=1800)
    assert again.returncode == 0, stderr
    assert f"--resume: {len(graded_before)} already graded, {5 - len(graded_before)} to grade" in stderr
    assert {p.parent.name: p.stat().st_mtime_ns for p in out.glob("*/results.json")
            if p.parent.name in graded_before} == graded_before
    assert sorted(_rows(out)) == [f"student{k}" for k in range(5)]


def test_resume_grades_again_a_submission_whose_content_changed_and_keeps_the_others(tmp_path):
    # issue 24, D6: a result is kept by what was graded (content, seed, grader), not by name
    subs = tmp_path / "subs"
    subs.mkdir()
    (subs / "same.py").write_text(ONE_FUNCTION)
    (subs / "edited.py").write_text(ONE_FUNCTION)
    out = tmp_path / "out"
    first = _cli(*sorted(subs.iterdir()), "--out", out, "--quiet")
    assert first.wait(timeout=1800) == 0, first.communicate()
    kept = (out / "same" / "results.json").stat().st_mtime_ns
    before = json.loads((out / "edited" / "results.json").read_text())
    assert before["extra_data"]["by_function"]["euler_angles_to_transform"]["score"] == 0
    edited = subs / "edited.py"
    stat = edited.stat()
    wrong = "raise ValueError('wrong on purpose')"
    edited.write_text(ONE_FUNCTION.replace(wrong, "return np.eye(4)".ljust(len(wrong))))
    os.utime(edited, ns=(stat.st_atime_ns, stat.st_mtime_ns))   # same size, same time: only the bytes
    assert edited.stat().st_size == stat.st_size
    again = _cli(*sorted(subs.iterdir()), "--out", out, "--resume")
    stdout, stderr = again.communicate(timeout=1800)
    assert again.returncode == 0, stderr
    assert "--resume: 1 already graded, 1 to grade" in stderr
    assert (out / "same" / "results.json").stat().st_mtime_ns == kept
    after = json.loads((out / "edited" / "results.json").read_text())
    assert after["extra_data"]["submission_sha256"] != before["extra_data"]["submission_sha256"]
    assert after["extra_data"]["by_function"]["euler_angles_to_transform"]["score"] > 0   # zero-angle case


def _processes_in_group(group: int) -> list[int]:
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[2]) == group and fields[0] != "Z":
                found.append(int(entry))
    return found


def test_grading_one_student_again_keeps_the_others_rows_and_a_second_grader_is_refused(tmp_path):
    submitted = tmp_path / "submitted"
    for student in ("alice", "bob"):
        (submitted / student / "workbook").mkdir(parents=True)
        write_reference_submission(submitted / student / "workbook" / "answers.py")
    out = tmp_path / "out"
    done = _cli("--by-student", submitted, "--out", out, "--quiet")
    assert done.wait(timeout=1800) == 0, done.communicate()
    assert {name: float(row["automatic_score"]) for name, row in _rows(out).items()} == {
        "alice": 100, "bob": 100}
    (submitted / "bob" / "workbook" / "answers.py").write_text(ONE_FUNCTION)
    with BatchLock(out):   # another grader on the same folder is refused, nothing written
        refused = _cli(submitted / "bob", "--out", out, "--quiet")
        _, stderr = refused.communicate(timeout=600)
        assert refused.returncode == 2 and "another grader" in stderr
    again = _cli(submitted / "bob", "--out", out, "--quiet")
    assert again.wait(timeout=1800) == 0, again.communicate()
    assert {name: float(row["automatic_score"]) for name, row in _rows(out).items()} == {
        "alice": 100, "bob": 0}

    # ... and the class at a glance
    summary = subprocess.run([sys.executable, "-m", "autograder", "summary", str(out)], cwd=REPO,
                             capture_output=True, text=True, timeout=300)
    assert summary.returncode == 0, summary.stderr
    assert summary.stdout.startswith("2 graded, 0 not graded")
    assert "euler_angles_to_transform                4.00    8  1 of 2" in summary.stdout
    assert "euler_angles_to_transform/" in summary.stdout.split("failed most often:")[1]
    assert (out / "summary.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "lms.csv").read_text().splitlines() == ["student,automatic_score,automatic_max_score",
                                                          "alice,100.0,100.0", "bob,0.0,100.0"]


def test_the_late_penalty_counts_started_days_from_nbgraders_timestamp(tmp_path):
    from datetime import datetime, timezone

    from autograder.grader import summary
    due = datetime(2026, 12, 20, 23, 59, tzinfo=timezone.utc)
    graded = {}
    for student, stamp in (("alice", "2026-12-20 22:00:00.5 UTC"), ("bob", "2026-12-21 00:30:00 UTC"),
                           ("carol", "2026-12-23 01:00:00 UTC"), ("dave", None)):
        folder = tmp_path / "submitted" / student / "workbook"
        folder.mkdir(parents=True)
        if stamp:
            (folder / "timestamp.txt").write_text(stamp + "\n")
        graded[student] = {"score": 90.0, "max_score": 100.0,
                           "extra_data": {"source": str(tmp_path / "submitted" / student)}}
    rows = summary.lms_csv(graded, due, 10.0).splitlines()
    assert rows[0] == ("student,automatic_score,automatic_max_score,submitted,days_late,late_penalty_percent,"
                       "final_automatic_score")
    assert [row.split(",")[4:] for row in rows[1:]] == [["0", "0.0", "90.0"], ["1", "10.0", "81.0"],
                                                         ["3", "30.0", "63.0"], ["0", "0.0", "90.0"]]
    assert rows[4].split(",")[3] == "unknown (not penalised)"
