"""A batch confines every failure to its own submission (autograder/batch.py, cli.py)."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from autograder.batch import BatchLock, output_names, write_atomically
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
