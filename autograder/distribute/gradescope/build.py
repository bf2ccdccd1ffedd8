"""Build Gradescope's ``autograder.zip``: ``python -m autograder.distribute.gradescope.build --out DIR``.

The zip holds, at its root, ``setup.sh`` and ``run_autograder`` (mode 755), the
project's source (``pyproject.toml``, ``README.md``, ``kinlib/``, ``autograder/``,
``data/``, no caches, tests, venv or notebooks) and ``requirements.txt``, the
pinned ``gradescope`` dependency group that ``setup.sh`` installs (``requirements()``
states the rule). The zip is reproducible: the same tree gives the same bytes.

The zip grades the cases the TA's CLI on this machine grades: the course's rigs
are bundled as ``course-data/`` where the CLI finds them (``--course-data DIR``
names another folder, ``--without-course-data`` leaves them out). By default it
grades only where bubblewrap works in Gradescope's container; ``--unsandboxed``
grades with resource limits only, and every results.json says so.
Design notes: docs/internals.md, section autograder/distribute/gradescope/build.py.
"""
from __future__ import annotations

import argparse
import re
import sys
import tomllib
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
HERE = Path(__file__).resolve().parent
SCRIPTS = ("setup.sh", "run_autograder")
FILES = ("pyproject.toml", "README.md")
FOLDERS = ("kinlib", "autograder", "data")
TIMESTAMP = (1980, 1, 1, 0, 0, 0)
SKIPPED_DIRS = {"__pycache__", ".ipynb_checkpoints", ".pytest_cache", ".hypothesis"}
SKIPPED_SUFFIXES = (".pyc", ".pyo", ".egg-info")
REQUIREMENTS = "requirements.txt"
SANDBOX_FILE = "sandbox.txt"     # only in a zip built with --unsandboxed: "limits-only"
SERVER_PACKAGES = ("jupyterlab", "voila", "nbgrader")   # servers: grading imports none of them
NOTEBOOK_READER = "nbformat"                            # from the test extra: nbgrader brought it


def _name(requirement: str) -> str:
    return re.match(r"[A-Za-z0-9_.-]+", requirement).group(0).lower()


def requirements(repo: Path = REPO) -> list[str]:
    """The ranges of what setup.sh installs (the ``gradescope`` dependency group must
    equal them): pyproject.toml's dependencies less ``SERVER_PACKAGES``, plus
    ``NOTEBOOK_READER`` with the range pyproject.toml gives it."""
    project = tomllib.loads((repo / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    everything = project["dependencies"] + [
        spec for extra in project.get("optional-dependencies", {}).values() for spec in extra]
    kept = [spec for spec in project["dependencies"] if _name(spec) not in SERVER_PACKAGES]
    reader = [spec for spec in everything if _name(spec) == NOTEBOOK_READER]
    missing = [name for name in (*SERVER_PACKAGES, NOTEBOOK_READER)
               if name not in {_name(spec) for spec in everything}]
    if missing:
        raise ValueError(f"pyproject.toml: no dependency named {', '.join(missing)} "
                         "(autograder/distribute/gradescope/build.py expects it)")
    return kept + reader[:1]


def _kept(path: Path, top: Path) -> bool:
    parts = path.relative_to(top).parts
    if any(part.startswith(".") or part in SKIPPED_DIRS or part.endswith(".egg-info")
           for part in parts):
        return False
    return path.is_file() and not path.name.endswith(SKIPPED_SUFFIXES)


def entries(repo: Path = REPO, course_data: Path | None = None) -> dict[str, tuple[Path, int]]:
    """``{name in the zip: (file, mode)}`` for everything the zip holds."""
    found = {name: (HERE / name, 0o755) for name in SCRIPTS}
    for name in FILES:
        found[name] = (repo / name, 0o644)
    for folder in FOLDERS:
        for path in sorted((repo / folder).rglob("*")):
            if _kept(path, repo):
                found[path.relative_to(repo).as_posix()] = (path, 0o644)
    if course_data is not None:
        for path in sorted(Path(course_data).iterdir()):
            if path.is_file() and not path.name.startswith("."):
                found[f"course-data/{path.name}"] = (path, 0o644)
    missing = [str(path) for path, _ in found.values() if not path.is_file()]
    if missing:
        raise FileNotFoundError(f"autograder.zip: missing {', '.join(missing)}")
    return dict(sorted(found.items()))


def build(out, repo: Path = REPO, course_data: Path | None = None, unsandboxed: bool = False) -> Path:
    """Write ``out/autograder.zip`` (``entries``, ``REQUIREMENTS`` and, ``unsandboxed``,
    ``SANDBOX_FILE``) and return its path."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    target = out / "autograder.zip"
    partial = target.with_suffix(".zip.partial")
    contents = {name: (path.read_bytes(), mode)
                for name, (path, mode) in entries(repo, course_data).items()}
    contents[REQUIREMENTS] = ((HERE / REQUIREMENTS).read_bytes(), 0o644)   # the lock's export
    if unsandboxed:
        contents[SANDBOX_FILE] = (b"limits-only\n", 0o644)
    with zipfile.ZipFile(partial, "w") as archive:
        for name, (data, mode) in sorted(contents.items()):
            info = zipfile.ZipInfo(name, date_time=TIMESTAMP)
            info.create_system = 3                      # Unix, so the mode counts
            info.external_attr = (0o100000 | mode) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, data, compress_type=zipfile.ZIP_DEFLATED, compresslevel=9)
    partial.replace(target)
    return target


def cli_course_rigs() -> Path | None:
    """The course rigs the CLI grades with here (bundled by default), or None."""
    from autograder.grader.cases import common
    return common.COURSE_DATA if common.COURSE_DATA.is_dir() else None


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m autograder.distribute.gradescope.build",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", required=True, metavar="DIR", help="folder for autograder.zip")
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--course-data", metavar="DIR", type=Path, default=None,
                       help="bundle the course rigs in DIR as course-data/ (default: the folder the "
                            "CLI uses, when there is one)")
    which.add_argument("--without-course-data", action="store_true",
                       help="leave the course rigs out (grade locally with KINLIB_COURSE_DATA=none "
                            "to compare)")
    parser.add_argument("--unsandboxed", action="store_true",
                        help="grade with resource limits only where bubblewrap cannot work in "
                             "Gradescope's container (default: refuse those submissions); "
                             "every results.json says so")
    args = parser.parse_args(argv)
    if args.course_data is not None and not args.course_data.is_dir():
        parser.error(f"--course-data: no such folder {args.course_data}")
    course_data = args.course_data
    if course_data is None and not args.without_course_data:
        course_data = cli_course_rigs()
    target = build(args.out, course_data=course_data, unsandboxed=args.unsandboxed)
    with zipfile.ZipFile(target) as archive:
        count = len(archive.infolist())
    print(f"wrote {target} ({count} files, {target.stat().st_size / 1e6:.1f} MB); course rigs: "
          + (f"bundled from {course_data}" if course_data else "not bundled (nor graded)")
          + "; sandbox: " + ("LIMITS-ONLY where bubblewrap cannot work (--unsandboxed)"
                             if args.unsandboxed else "bubblewrap, or the submission is not graded"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
