"""The README and the guides stay short, and name only things that exist.

The README is read first and fast: it says what the project is, the two
commands and where each reader goes next, and the detail lives in docs/ and
CONTRIBUTING.md. A file moved or a target renamed in the code and left in a
guide sends a reader to an error, so every link, repository path, make target
and ``python -m`` module the guides name is checked here.
"""
import importlib.util
import re

import pytest

from conftest import REPO

README = REPO / "README.md"
GUIDES = [README, REPO / "CONTRIBUTING.md", *sorted((REPO / "docs").glob("*.md"))]
TOP_LEVEL = ("kinlib/", "autograder/", "notebooks/", "data/", "docs/", "tests/", "requirements/", ".ci/")


def _ids(paths):
    return [str(p.relative_to(REPO)) for p in paths]


def test_the_readme_is_at_most_150_lines():
    assert len(README.read_text().splitlines()) <= 150


def test_the_readme_starts_with_the_two_commands():
    lines = README.read_text().splitlines()
    block = lines[lines.index("```sh") + 1:]
    assert [line.split()[:2] for line in block[:2]] == [["make", "lab"], ["make", "test"]]
    assert block[2] == "```"


def test_the_readme_links_every_guide():
    text = README.read_text()
    for guide in ("docs/grading.md", "docs/ta-guide.md", "docs/lecturer.md", "docs/security.md",
                  "CONTRIBUTING.md"):
        assert f"]({guide})" in text, guide


@pytest.mark.parametrize("guide", GUIDES, ids=_ids(GUIDES))
def test_every_relative_link_leads_to_a_file(guide):
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", guide.read_text()):
        if "://" in target:
            continue
        assert (guide.parent / target).exists(), f"{guide.name}: link to {target}"


@pytest.mark.parametrize("guide", GUIDES, ids=_ids(GUIDES))
def test_every_repository_path_named_exists(guide):
    for quoted in re.findall(r"`([^`\s]+)`", guide.read_text()):
        path = quoted.rstrip(".,:;")
        if not path.startswith(TOP_LEVEL) or any(c in path for c in "<>*{}$"):
            continue
        assert (REPO / path).exists(), f"{guide.name}: `{quoted}` is not in the repository"


def _make_targets() -> set[str]:
    return set(re.findall(r"^([a-z][a-z-]*):", (REPO / "Makefile").read_text(), re.M))


@pytest.mark.parametrize("guide", GUIDES, ids=_ids(GUIDES))
def test_every_make_target_named_exists(guide):
    named = set(re.findall(r"\bmake ([a-z][a-z-]+)\b", guide.read_text()))
    named -= {"sure", "it", "the", "a"}          # prose: "make sure", "make it"
    assert named <= _make_targets(), f"{guide.name}: {sorted(named - _make_targets())}"


def test_every_make_target_says_what_it_does_in_make_help():
    helped = set(re.findall(r"^## ([a-z][a-z-]*):", (REPO / "Makefile").read_text(), re.M))
    assert _make_targets() <= helped, sorted(_make_targets() - helped)


@pytest.mark.parametrize("guide", GUIDES, ids=_ids(GUIDES))
def test_every_python_module_named_can_be_run(guide):
    for module in set(re.findall(r"python -m ([A-Za-z_][\w.]*)", guide.read_text())):
        if module in {"pip", "venv", "pytest"}:
            continue
        assert importlib.util.find_spec(module) is not None, f"{guide.name}: python -m {module}"
