"""Similarity hints: a copied function with renamed variables is flagged, own work is not.

The answers come from the test corpus (tests/submissions): the base
solution's forward_kinematics, the same copied with every variable renamed,
comments added and the spacing changed, and an alternative written in
another way (children lists and a stack).
"""
import ast
import re

import pytest

from autograder.grader import similarity
from submissions import build

FK = "forward_kinematics"


def _function(text: str, name: str) -> str:
    tree = ast.parse(text)
    node = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == name][-1]
    return "\n".join(text.splitlines()[node.lineno - 1:node.end_lineno]) + "\n"


def own_fk() -> str:
    return _function(build.BASE.read_text(), FK)


def renamed(code: str) -> str:
    """``code`` with its variables renamed, a comment per line and wider spacing."""
    names = {"m": "count", "T": "poses", "done": "finished", "remaining": "left", "progress": "moved",
             "i": "k", "bone": "b", "p": "par", "parent_T": "above", "rest": "R0", "local": "L",
             "skeleton": "bones"}
    out = re.sub(r"(?<!\.)\b(" + "|".join(names) + r")\b", lambda match: names[match.group(1)], code)
    out = out.replace(" = ", "  =  ").replace(", ", " , ")
    return "\n".join(line + ("   # my own step" if line.strip() else "") for line in out.splitlines()) + "\n"


def other_fk() -> str:
    snippet = build.HERE / "alternatives" / "fk_topological_children.py"
    return _function(snippet.read_text(), FK)


def test_renaming_variables_comments_and_spacing_change_no_token():
    assert similarity.normalised_tokens(renamed(own_fk()), FK) == similarity.normalised_tokens(own_fk(), FK)
    assert similarity.normalised_tokens(other_fk(), FK) != similarity.normalised_tokens(own_fk(), FK)


def test_tokens_keep_attributes_and_globals_and_drop_the_docstring():
    code = 'def f(a):\n    """Any words."""\n    b = np.linalg.inv(a.rest_T)  # note\n    return b[0] + 2.5\n'
    assert similarity.normalised_tokens(code, "f") == [
        "def", "f", "(", "V", ")", ":", ";", "{", "V", "=", "np", ".", "linalg", ".", "inv", "(", "V", ".",
        "rest_T", ")", ";", "return", "V", "[", "N", "]", "+", "N", ";", "}"]


def test_a_copied_function_is_flagged_and_own_work_is_not():
    answers = {"alice": {FK: own_fk()}, "bob": {FK: renamed(own_fk())}, "carol": {FK: other_fk()}}
    hints = similarity.similar_pairs(answers)
    assert [(h.a, h.b, h.function) for h in hints] == [("alice", "bob", FK)]
    assert hints[0].score == 1.0 and hints[0].shared == hints[0].size_a >= similarity.MIN_FINGERPRINTS
    everything = similarity.similar_pairs(answers, threshold=1e-9)   # what carol shares is little
    assert all(h.score < 0.3 for h in everything if "carol" in (h.a, h.b)), everything


def test_the_released_stub_is_boilerplate_and_a_stub_is_too_short_to_compare():
    stub = similarity.released_stub(FK)
    assert "raise NotImplementedError()" in stub
    assert similarity.similar_pairs({"a": {FK: stub}, "b": {FK: stub}}) == []


def test_code_shared_by_more_than_common_answers_is_not_a_hint():
    answers = {f"s{k:02d}": {FK: renamed(own_fk()) if k % 2 else own_fk()} for k in range(similarity.COMMON + 1)}
    assert similarity.similar_pairs(answers) == []
    assert len(similarity.similar_pairs(dict(list(answers.items())[:similarity.COMMON]))) == 45


def test_the_hints_and_their_csv_are_the_same_on_every_run():
    answers = {"bob": {FK: renamed(own_fk())}, "alice": {FK: own_fk()}, "carol": {FK: other_fk()}}
    first = similarity.similarity_csv(similarity.similar_pairs(answers, threshold=0.01))
    again = similarity.similarity_csv(similarity.similar_pairs(dict(reversed(answers.items())), threshold=0.01))
    assert first == again
    assert first.splitlines()[0] == ",".join(similarity.CSV_HEADER)
    assert first.splitlines()[1].startswith(f"alice,bob,{FK},1.0000,")


@pytest.mark.parametrize("code", ["def forward_kinematics(:\n", "", "x = 1\n", "def other(a):\n    return a\n"])
def test_an_unreadable_or_missing_answer_has_no_tokens(code):
    assert similarity.normalised_tokens(code, FK) == []
