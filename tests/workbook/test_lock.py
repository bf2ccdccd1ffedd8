"""The lock: uv.lock, the files exported from it, pyproject.toml and environment.yml agree.

Every install reads an exported file (requirements/test.txt for `make`,
requirements/bench.txt for `make bench`, release_files/requirements.txt for
the student release, gradescope/requirements.txt for Gradescope's image, environment.yml through requirements/test.txt), so
these tests check that each exported pin is the locked version, that the
locked versions satisfy pyproject's ranges, that each file holds the whole
set it needs (pip installs it with --no-deps), and that the venv the tests
run in is that set. `make lock-export` rewrites the exported files.
"""
import re
import sys
import tomllib
from importlib import metadata

import pytest
import yaml
from packaging.markers import Marker
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

from conftest import REPO

RELEASE_FILES = REPO / "autograder" / "distribute" / "release_files"
EXPORTS = {
    "requirements/test.txt": (["project", "test", "build"]),
    "requirements/bench.txt": (["project", "test", "bench", "build"]),
    "autograder/distribute/release_files/requirements.txt": (["workbook", "build"]),
    "requirements/student-accounts.txt": (["student-accounts", "build"]),
    "autograder/distribute/gradescope/requirements.txt": (["gradescope"]),
}


def _pyproject(path=REPO / "pyproject.toml") -> dict:
    return tomllib.loads(path.read_text())


def _lock() -> dict[str, set[str]]:
    """Locked versions by canonical name (a package may have one per Python range)."""
    versions = {}
    for package in tomllib.loads((REPO / "uv.lock").read_text())["package"]:
        versions.setdefault(canonicalize_name(package["name"]), set()).add(package["version"])
    return versions


def _exported(relative: str) -> list[tuple[str, str, str]]:
    """(name, version, marker) of each pin in an exported requirements file."""
    text = (REPO / relative).read_text()
    pins = []
    for line in text.splitlines():
        if not line or line[0] in " #\t-":
            continue
        requirement, _, marker = line.rstrip(" \\").partition(";")
        name, _, version = requirement.strip().partition("==")
        assert version, f"{relative}: {line!r} is not pinned with =="
        pins.append((canonicalize_name(name), version, marker.strip()))
    return pins


def _requirements(groups: list[str]) -> list[Requirement]:
    pyproject = _pyproject()
    listed = []
    for group in groups:
        if group == "project":
            listed += pyproject["project"]["dependencies"]
        elif group in pyproject["project"]["optional-dependencies"]:
            listed += pyproject["project"]["optional-dependencies"][group]
        else:
            listed += pyproject["dependency-groups"][group]
    while any(isinstance(item, dict) for item in listed):   # PEP 735 {include-group = ...}
        listed = [text for item in listed for text in
                  (pyproject["dependency-groups"][item["include-group"]] if isinstance(item, dict)
                   else [item])]
    return [Requirement(text) for text in listed]


def _environment(python: str) -> dict:
    """Marker environment of CPython ``python`` ('3.11', '3.13') on this platform."""
    from packaging.markers import default_environment

    environment = default_environment()
    environment.update(python_version=python, python_full_version=f"{python}.0")
    return environment


@pytest.mark.parametrize("relative", EXPORTS)
def test_every_exported_pin_is_a_locked_version_with_hashes(relative):
    locked = _lock()
    pins = _exported(relative)
    assert pins, relative
    for name, version, _ in pins:
        assert version in locked.get(name, ()), f"{relative}: {name}=={version} is not in uv.lock"
    text = (REPO / relative).read_text()
    assert len(re.findall(r"^[A-Za-z0-9]", text, re.M)) == len(pins)   # nothing else to install
    assert all("--hash=sha256:" in block for block in re.split(r"\n(?=\S)", text)
               if block and not block.startswith("#")), f"{relative}: a pin without its hash"


@pytest.mark.parametrize("python", ["3.11", "3.12", "3.13", "3.14"])
@pytest.mark.parametrize("relative", EXPORTS)
def test_each_export_holds_what_its_users_need_on_every_current_python(relative, python):
    # pip installs these with --no-deps: every direct requirement must be there, in a
    # version its range allows, for each Python the project supports
    environment = _environment(python)
    chosen = {}
    for name, version, marker in _exported(relative):
        if not marker or Marker(marker).evaluate(environment):
            assert name not in chosen, f"{relative}: two pins of {name} for Python {python}"
            chosen[name] = version
    for requirement in _requirements(EXPORTS[relative]):
        if requirement.marker and not requirement.marker.evaluate(environment):
            continue
        name = canonicalize_name(requirement.name)
        assert name in chosen, f"{relative} lacks {requirement} on Python {python}"
        assert requirement.specifier.contains(Version(chosen[name]), prereleases=True), \
            f"{relative}: {name}=={chosen[name]} is outside pyproject's {requirement}"


def test_the_lock_covers_every_python_the_project_accepts():
    pyproject = _pyproject()
    lock = tomllib.loads((REPO / "uv.lock").read_text())
    assert pyproject["project"]["requires-python"] == ">=3.11"
    assert lock["requires-python"] == pyproject["project"]["requires-python"]
    release = _pyproject(RELEASE_FILES / "pyproject.toml")
    assert release["project"]["requires-python"] == ">=3.11"


def test_the_release_asks_for_the_workbook_group_with_the_same_ranges():
    release = _pyproject(RELEASE_FILES / "pyproject.toml")["project"]["dependencies"]
    workbook = _pyproject()["dependency-groups"]["workbook"]
    assert sorted(release) == sorted(workbook)
    runtime = {canonicalize_name(Requirement(r).name): Requirement(r).specifier
               for r in _pyproject()["project"]["dependencies"]}
    for text in workbook:   # the release is a part of the project: the same ranges
        requirement = Requirement(text)
        assert runtime[canonicalize_name(requirement.name)] == requirement.specifier, text


def test_environment_yml_installs_the_lock_with_pip():
    environment = yaml.safe_load((REPO / "environment.yml").read_text())
    assert environment["channels"] == ["conda-forge"]
    conda = [d for d in environment["dependencies"] if isinstance(d, str)]
    pip = [d for d in environment["dependencies"] if isinstance(d, dict)]
    assert conda == ["python=3.11", "pip"]
    assert pip == [{"pip": ["-r requirements/test.txt"]}]
    text = (REPO / "environment.yml").read_text()
    assert "pip install --no-deps --no-build-isolation -e ." in text
    assert "-r requirements/bench.txt" in text


def test_the_test_venv_is_the_locked_set():
    # what `make test` installed: every locked package of requirements/test.txt that
    # applies to this Python, at its locked version (a venv from an older lock, or one
    # that resolved the day's newest, fails here first)
    from packaging.markers import default_environment

    environment = default_environment()
    wrong = []
    for name, version, marker in _exported("requirements/test.txt"):
        if marker and not Marker(marker).evaluate(environment):
            continue
        try:
            installed = metadata.version(name)
        except metadata.PackageNotFoundError:
            wrong.append(f"{name} not installed (locked {version})")
            continue
        if Version(installed) != Version(version):
            wrong.append(f"{name} {installed} (locked {version})")
    assert not wrong, f"{sys.prefix} is not the locked set: " + "; ".join(wrong)


def test_make_installs_from_the_lock_with_hashes_and_no_resolution():
    makefile = (REPO / "Makefile").read_text()
    assert "pip install --quiet --require-hashes --no-deps -r $(LOCK)" in makefile
    assert "LOCK   := requirements/test.txt" in makefile
    assert "--no-deps --no-build-isolation -e ." in makefile
    release = (RELEASE_FILES / "Makefile").read_text()
    assert "--require-hashes --no-deps -r requirements.txt" in release
    for text in (makefile, release):
        assert "install --quiet --upgrade pip" not in text   # no tool from the day either


def test_the_release_readme_gives_the_same_installs_as_its_makefile():
    # a student without make types the README's lines; with make, the Makefile's run
    makefile = [line.strip().replace(" --quiet", "").replace(".venv/bin/python ", "")
                for line in (RELEASE_FILES / "Makefile").read_text().splitlines() if "pip install" in line]
    readme = [line.strip().replace(".venv/bin/python ", "")
              for line in (RELEASE_FILES / "README.md").read_text().splitlines()
              if line.startswith(".venv/bin/python -m pip install")]
    assert makefile and makefile == readme
    conda = (RELEASE_FILES / "environment.yml").read_text()
    assert "pip install --no-deps --no-build-isolation -e ." in conda
    assert yaml.safe_load(conda)["dependencies"][-1] == {"pip": ["-r requirements.txt"]}
