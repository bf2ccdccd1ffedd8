"""docs/ta-guide.md gives only commands that exist, with options they take.

The guide is the TA's term step by step; a command renamed in the code and
left in the guide would send a TA to an error in the middle of grading. So
every command in its code blocks is checked against what answers it: each
``python -m autograder ...`` against that command's own ``--help`` (its
subcommand and every ``--option`` it uses), each ``make TARGET`` against the
Makefile, each ``nbgrader SUBCOMMAND`` against nbgrader's own list.
"""
import re
import subprocess
import sys

import pytest

from conftest import REPO

GUIDE = REPO / "docs" / "ta-guide.md"


def _guide_commands() -> list[str]:
    """The command lines of the guide's indented code blocks and `inline` commands."""
    text = GUIDE.read_text()
    blocks = [line.strip() for line in text.splitlines() if line.startswith("    ")]
    inline = re.findall(r"`((?:python|make|nbgrader) [^`]+)`", text)
    return [line.split("#")[0].strip() for line in blocks + inline if line.split("#")[0].strip()]


def _autograder_commands():
    return sorted({line for line in _guide_commands() if line.startswith("python -m autograder")})


def test_the_readme_links_the_ta_guide():
    assert "docs/ta-guide.md" in (REPO / "README.md").read_text()


def test_the_guide_has_commands_of_every_front_end():
    commands = _guide_commands()
    for start in ("python -m autograder grade", "python -m autograder summary",
                  "python -m autograder course preflight", "nbgrader autograde",
                  "nbgrader export", "make gradescope", "make course"):
        assert any(line.startswith(start) for line in commands), start


@pytest.mark.parametrize("command", _autograder_commands())
def test_every_autograder_command_in_the_guide_takes_its_options(command):
    words = command.split()[2:]                          # after "python -m"
    program = [w for w in words if not w.startswith("-")]
    # the module and its subcommands: words up to the first that is an argument value
    module, *rest = program
    subcommands = []
    for word in rest:
        if word in ("grade", "summary", "cases", "course", "init", "preflight", "student-python"):
            subcommands.append(word)
        else:
            break
    done = subprocess.run([sys.executable, "-m", module, *subcommands, "--help"], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, f"{command}: {done.stderr[-500:]}"
    for option in (w.split("=")[0] for w in words if w.startswith("--")):
        assert option in done.stdout, f"{command}: {option} is not in its --help"


def test_every_make_target_in_the_guide_is_in_the_makefile():
    targets = set(re.findall(r"^([a-z][a-z-]*):", (REPO / "Makefile").read_text(), re.M))
    used = {line.split()[1] for line in _guide_commands() if line.startswith("make ")}
    assert used and used <= targets, used - targets


def test_every_nbgrader_subcommand_in_the_guide_is_one_nbgrader_has():
    from nbgrader.apps.nbgraderapp import NbGraderApp
    used = {line.split()[1] for line in _guide_commands() if line.startswith("nbgrader ")}
    assert used and used <= set(NbGraderApp.subcommands), used - set(NbGraderApp.subcommands)
