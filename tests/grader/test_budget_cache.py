"""The reference's CPU times are kept on disk and used again only where they hold.

``autograder.grader.budget_cache``: used while the grader, the cases (seed),
the machine, Python and numpy are the same; measured again when any of them
changes, when the file is unreadable or forged, and with ``recalibrate``. The
measurement itself is replaced by a counter here (no sandbox, no timing):
these tests check which path was taken, not how long it took.
"""
import json

import pytest

from autograder.grader import batch, budget_cache, budgets
from autograder.grader.cases import DEFAULT_SEED
from autograder.grader.judging import cases_of

FUNCTION = "euler_angles_to_transform"   # the cheapest function's cases to build


@pytest.fixture
def measured(tmp_path, monkeypatch):
    """``budgets.calibrate`` replaced by one that records each call and says 0.01 s per case;
    the cache in tmp_path; the in-process memory emptied."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(budgets, "_MEASURED", {})
    calls = []

    def calibrate(functions, seed, limits=None):
        calls.append((tuple(functions), seed))
        return {case.id: budgets.Budget.from_reference(0.01)
                for name in functions for case in cases_of(name, seed)}

    monkeypatch.setattr(budgets, "calibrate", calibrate)
    return calls


def _fresh_process(monkeypatch):
    """As a new grader process: nothing measured in memory."""
    monkeypatch.setattr(budgets, "_MEASURED", {})


def test_a_second_run_reads_the_budgets_from_the_cache_instead_of_measuring(measured, monkeypatch):
    first = budgets.budgets_for([FUNCTION], DEFAULT_SEED)
    _fresh_process(monkeypatch)
    second = budgets.budgets_for([FUNCTION], DEFAULT_SEED)
    assert len(measured) == 1
    assert {k: b.seconds for k, b in first.items()} == {k: b.seconds for k, b in second.items()}
    assert not any(b.cached for b in first.values()) and all(b.cached for b in second.values())
    assert {b.measured_at for b in second.values()} == {b.measured_at for b in first.values()}
    assert budgets.provenance(second)["measured"] == "cached"
    assert budgets.provenance(first)["measured"] == "now"


def test_the_cache_file_is_in_xdg_cache_home_and_names_its_key(measured, tmp_path):
    budgets.budgets_for([FUNCTION], DEFAULT_SEED)
    files = list((tmp_path / "cache" / "kinematics-workbook" / "budgets").glob(f"{FUNCTION}-*.json"))
    assert len(files) == 1
    stored = json.loads(files[0].read_text())
    assert stored["key"]["grader_version"] == batch.grader_version()
    assert stored["key"]["seed"] == DEFAULT_SEED
    assert set(stored["key"]["machine"]) >= {"cpu_model", "cpu_count", "python", "numpy"}
    assert set(stored["reference_seconds"]) == {case.id for case in cases_of(FUNCTION, DEFAULT_SEED)}


@pytest.mark.parametrize("change", ["grader_version", "seed", "cpu_model", "cpu_count", "python",
                                    "numpy"])
def test_the_budgets_are_measured_again_when_a_part_of_the_key_changes(measured, monkeypatch, change):
    budgets.budgets_for([FUNCTION], DEFAULT_SEED)
    _fresh_process(monkeypatch)
    seed = DEFAULT_SEED
    if change == "grader_version":
        monkeypatch.setattr(batch, "grader_version", lambda: "another-grader")
    elif change == "seed":
        seed = DEFAULT_SEED + 1
    elif change == "cpu_model":   # another machine
        monkeypatch.setattr(budget_cache, "cpu_model", lambda: "a faster CPU")
    else:
        machine = budget_cache.machine

        def other_machine():
            parts = machine()
            parts[{"cpu_count": "cpu_count", "python": "python", "numpy": "numpy"}[change]] = "other"
            return parts
        monkeypatch.setattr(budget_cache, "machine", other_machine)
    again = budgets.budgets_for([FUNCTION], seed)
    assert len(measured) == 2 and measured[1][1] == seed
    assert not any(b.cached for b in again.values())


@pytest.mark.parametrize("damage", ["not json", "another key", "a case missing", "negative time"])
def test_an_unreadable_or_forged_cache_file_is_measured_again(measured, monkeypatch, tmp_path, damage):
    budgets.budgets_for([FUNCTION], DEFAULT_SEED)
    [path] = (tmp_path / "cache" / "kinematics-workbook" / "budgets").glob(f"{FUNCTION}-*.json")
    stored = json.loads(path.read_text())
    if damage == "not json":
        path.write_text("{ half a file")
    else:
        if damage == "another key":
            stored["key"]["machine"]["cpu_model"] = "someone else's CPU"
        elif damage == "a case missing":
            stored["reference_seconds"].popitem()
        else:
            stored["reference_seconds"][next(iter(stored["reference_seconds"]))] = -1.0
        path.write_text(json.dumps(stored))
    _fresh_process(monkeypatch)
    again = budgets.budgets_for([FUNCTION], DEFAULT_SEED)
    assert len(measured) == 2 and not any(b.cached for b in again.values())
    _fresh_process(monkeypatch)   # and the file is whole again
    assert all(b.cached for b in budgets.budgets_for([FUNCTION], DEFAULT_SEED).values())


def test_recalibrate_measures_again_whatever_the_cache_and_memory_hold(measured):
    budgets.budgets_for([FUNCTION], DEFAULT_SEED)
    budgets.budgets_for([FUNCTION], DEFAULT_SEED)   # from memory
    assert len(measured) == 1
    again = budgets.budgets_for([FUNCTION], DEFAULT_SEED, recalibrate=True)
    assert len(measured) == 2 and not any(b.cached for b in again.values())


def test_a_cache_that_cannot_be_written_only_means_measuring_next_time(measured, monkeypatch, tmp_path):
    (tmp_path / "cache").write_text("a file where the folder would be")
    assert budgets.budgets_for([FUNCTION], DEFAULT_SEED)
    _fresh_process(monkeypatch)
    budgets.budgets_for([FUNCTION], DEFAULT_SEED)
    assert len(measured) == 2


def test_results_json_says_which_budgets_were_used(measured, monkeypatch, tmp_path):
    from autograder.grader.grade import grade_submission

    submission = tmp_path / "nothing.py"
    submission.write_text("x = 1\n")   # defines nothing: no child needs to start
    now = grade_submission(submission, functions=[FUNCTION]).gradescope()["extra_data"]["budgets"]
    _fresh_process(monkeypatch)
    cached = grade_submission(submission, functions=[FUNCTION]).gradescope()["extra_data"]["budgets"]
    assert now["measured"] == "now" and cached["measured"] == "cached"
    assert cached["measured_at"] == now["measured_at"] and len(now["measured_at"]) == 1
    assert cached["cache"] == str(tmp_path / "cache" / "kinematics-workbook" / "budgets")
