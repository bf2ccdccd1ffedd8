"""Every simple wrong-branch variant of the reference loses points on its own function.

The variants are generated from autograder/reference/*.py by tests/mutation.py
(one small change each: boundaries, off-by-one indices and constants, swapped
branch returns, dropped clamps and copies, swapped matrix products, ...) and
graded in this process on the grader's own cases with the grader's own judge
(autograder.grader.nbgrader_checks.run_cases); one test grades a few of them through
grade_submission (the CLI's path, a sandboxed child per function) and checks
the two give the same scores.

EQUIVALENT lists the variants that keep full marks because they behave like
the reference on every input the spec allows, each with the reason. An entry
names a mutant by its key (``before -> after``) or a group by the first line
of the statement changed (its ``site``); every entry must still match a
generated variant that keeps full marks, so the list cannot go stale.

``python tests/mutation.py`` prints the mutation score per function.
"""
import pytest

import mutation
from autograder.grader.cases import BONUS_POINTS, POINTS, points_of
from autograder.grader.grade import grade_submission

FUNCTIONS = [*POINTS, *BONUS_POINTS]

EQUIVALENT = {
    "forward_kinematics": {
        "if len(stack) > m:":
            "the guard only fires on a cycle, and the spec's skeletons have none (their "
            "parent pointers form a forest); deleting it changes nothing on valid input",
        "known[j] = True":
            "marking a bone as known only saves work: without it each bone's ancestors "
            "are computed again, with the same products, to the same values",
        "while j != -1 and (not known[j]):":
            "leaving out `not known[j]` is the same as never marking bones known (above)",
    },
    "catmull_rom_interpolation": {
        "if t <= times[0]:":
            "`t < times[0]` differs only at t = t_0, where the first segment's cubic has "
            "s = 0.0 exactly and coefficients (1, 0, 0, 0): exactly p_0 (with one key, "
            "t = t_0 reaches the t >= t_last branch: p_last = p_0)",
        "values[0].copy() -> values[0]":
            "values is the function's own array (np.array of the keys' values): a view of "
            "it shares nothing with the caller",
        "values[-1].copy() -> values[-1]":
            "as for values[0]: a view of the function's own array shares nothing with the caller",
        "np.searchsorted(times, t, side='right') -> np.searchsorted(times, t, side='left')":
            "differs only at an interior key t = t_k, where side='left' picks segment k-1 "
            "at s = 1.0 exactly, whose cubic has coefficients (0, 0, 1, 0): exactly p_k",
    },
    "end_effectors_objective_and_gradient": {
        "bone.copy() -> bone":
            "the copy guards against the caller editing the skeleton after the call, "
            "which the spec neither does nor promises anything about; f, grad_f and "
            "proj_z never write to the bones",
        "np.asarray(xb0, dtype=float).reshape(-1).copy() -> np.asarray(xb0, dtype=float).reshape(-1)":
            "as the skeleton's copy: only the caller editing xb0 afterwards could tell",
        "transformed_tips(copy_skeleton_at(skeleton, A), b) - xb0 -> "
        "xb0 - transformed_tips(copy_skeleton_at(skeleton, A), b)":
            "f is the squared length of the residual, and ‖-r‖² = ‖r‖² exactly (negation "
            "is exact in floating point); grad_f has its own residual",
        "if xb0.size != 3 * b.size:":
            "the check only rejects invalid input (xb0 not 3 entries per effector); the "
            "spec has no Raises for it",
    },
    "line_search": {
        "for _ in range(MAX_HALVINGS + 1):":
            "changes the cap on halvings by one or two (63 to 66 tries); the spec leaves "
            "the cap to the solver anywhere from 30 to 100 halvings",
    },
    "projected_gradient_descent": {
        "if not np.any(dz):":
            "stopping on a zero gradient is a shortcut: with dz = 0, f(proj_z(z + σ·0)) = "
            "f(z) (z is feasible) is never lower, line_search returns 0 and the loop "
            "stops at the same z one test later",
        "if sigma == 0:":
            "stopping on σ = 0 is a shortcut: z = proj_z(z + 0·dz) = z (feasible), so the "
            "remaining iterations repeat the same step of 0; comparing with 1 or -1 "
            "instead never stops (σ is 0 or 10000/2^k), which is the same",
    },
}


@pytest.mark.parametrize("function", FUNCTIONS)
def test_every_generated_mutant_of_the_reference_loses_points_on_its_function(function):
    generated = mutation.mutants(function)
    assert len(generated) >= 10, f"only {len(generated)} mutants of {function}: the generator broke"
    full_marks = [m for m in generated if mutation.graded_score(m) >= points_of(function)]
    not_caught = [str(m) for m in full_marks if not mutation.is_listed(m, EQUIVALENT)]
    assert not_caught == [], f"{len(not_caught)} of {len(generated)} mutants keep full marks"
    stale = [entry for entry in EQUIVALENT.get(function, {})
             if not any(entry in (m.key, m.site) for m in full_marks)]
    assert stale == [], f"EQUIVALENT entries that match no mutant keeping full marks: {stale}"


def test_every_mutation_operator_applies_somewhere_in_the_reference():
    used = {m.operator for name in FUNCTIONS for m in mutation.mutants(name)}
    assert used == set(mutation.OPERATORS)


def test_equivalent_entries_name_functions_and_give_reasons():
    assert set(EQUIVALENT) <= set(FUNCTIONS)
    assert all(len(reason) > 40 for entries in EQUIVALENT.values() for reason in entries.values())


def test_the_generator_makes_issue_18s_mutant_and_the_cases_catch_it():
    """Issue 18: p_0 returned for t >= t_last scored full marks."""
    issue = [m for m in mutation.mutants("catmull_rom_interpolation")
             if m.key == "values[-1].copy() -> values[0].copy()"]
    assert len(issue) == 1 and issue[0].operator == "return-swap"
    failed = {r.id.split("/", 1)[1] for r in mutation.graded_results(issue[0]) if not r.passed}
    assert {"at-the-last-key-uneven", "just-after-the-last-key", "long-after-the-last-key"} <= failed


AGREEMENT_SAMPLE = [   # (function, key): caught and equivalent ones, cheap functions
    ("catmull_rom_interpolation", "values[-1].copy() -> values[0].copy()"),
    ("catmull_rom_interpolation",
     "np.searchsorted(times, t, side='right') -> np.searchsorted(times, t, side='left')"),
    ("line_search", "z + sigma * dz -> sigma * dz"),
    ("euler_angles_to_transform", "_rotation_x(twist2) @ _rotation_z(bend) -> _rotation_z(bend) @ _rotation_x(twist2)"),
    ("copy_skeleton_at", "A[3 * i:3 * i + 3].copy() -> A[3 * i:3 * i + 3]"),
]


def test_in_process_scores_of_mutants_are_the_cli_scores(tmp_path):
    """The mutation check grades in this process; grade_submission (a sandboxed child)
    gives the same score, case by case, for a sample of mutants."""
    by_key = {(m.function, m.key): m for name in {f for f, _ in AGREEMENT_SAMPLE}
              for m in mutation.mutants(name)}
    for k, (function, key) in enumerate(AGREEMENT_SAMPLE):
        mutant = by_key[function, key]
        path = tmp_path / f"mutant_{k}.py"
        path.write_text(mutant.submission_text())
        report = grade_submission(path, functions=[function])
        in_process = mutation.graded_results(mutant)
        assert [(c.id, c.passed) for c in report.cases] == [(r.id, r.passed) for r in in_process], key
        assert report.by_function()[function][0] == mutation.graded_score(mutant), key
    scores = {key: mutation.graded_score(by_key[f, key]) for f, key in AGREEMENT_SAMPLE}
    assert scores[AGREEMENT_SAMPLE[1][1]] == POINTS["catmull_rom_interpolation"]   # equivalent
    assert scores[AGREEMENT_SAMPLE[0][1]] < POINTS["catmull_rom_interpolation"]
