"""environment.yml (conda) and pyproject.toml (pip) name the same packages."""
import re
import tomllib

import yaml

from conftest import REPO


def _name(requirement: str) -> str:
    return re.split(r"[<>=!~ \[;]", requirement.strip(), maxsplit=1)[0].lower().replace("_", "-")


def _pyproject():
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    runtime = project["dependencies"]
    test = project["optional-dependencies"]["test"]
    return runtime, test


def _conda():
    env = yaml.safe_load((REPO / "environment.yml").read_text())
    conda = [d for d in env["dependencies"] if isinstance(d, str)]
    pip = [d for d in env["dependencies"] if isinstance(d, dict)]
    return conda, pip, env


def test_environment_names_the_same_packages_as_pyproject():
    runtime, test = _pyproject()
    conda, _, _ = _conda()
    conda_names = {_name(d) for d in conda} - {"python", "pip"}
    assert conda_names == {_name(r) for r in runtime + test}


def test_environment_uses_the_same_version_ranges_as_pyproject():
    runtime, test = _pyproject()
    conda, _, _ = _conda()
    ranges = {_name(d): d[len(_name(d)):].replace(" ", "") for d in conda}
    for requirement in runtime + test:
        assert ranges[_name(requirement)] == requirement[len(_name(requirement)):].replace(" ", ""), requirement


def test_environment_is_conda_forge_python_311_and_installs_the_repo_with_pip():
    conda, pip, env = _conda()
    assert env["channels"] == ["conda-forge"]
    assert "python=3.11" in conda
    assert pip == [{"pip": ["-e ."]}]


def test_environment_names_every_other_extra_in_a_comment_with_its_pip_command():
    # extras beyond runtime and test (bench: the peers of `make bench`) are optional and
    # pip-only; environment.yml must still say how to get them, with the same ranges
    extras = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    text = (REPO / "environment.yml").read_text()
    comments = " ".join(line for line in text.splitlines() if line.lstrip().startswith("#"))
    for extra, requirements in extras.items():
        if extra == "test":
            continue
        assert f"pip install -e '.[{extra}]'" in comments, extra
        for requirement in requirements:
            assert requirement.replace(" ", "") in comments.replace(" ", ""), requirement
