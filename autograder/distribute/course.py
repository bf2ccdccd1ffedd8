"""An nbgrader course for the workbook, ready in one command.

    python -m autograder course init DIR [--course-id ID] [--exchange PATH] [--unsandboxed] [--jupyterhub]
                                                              (make course DIR=...)
    python -m autograder course preflight [--assignment ID]   (before nbgrader autograde)
    python -m autograder course student-python PYDIR

``init_course`` makes DIR a course folder nbgrader runs from: ``nbgrader_config.py``
(course id, gradebook, exchange, an autograde cell timeout derived from the
grader's CPU budgets, ``autograde_timeout``); the assignments ``workbook``
(notebooks 01–07, 100 points) and ``bonus`` (notebook 08), generated and ready
to release; the exchange with nbgrader's modes (``EXCHANGE_MODES``); the
sandboxed autograde kernel (``autograder.grader.sandbox_kernel``); ``DIR/README.md``
with a term's commands; optionally the students' Python (``--student-python``,
``make_student_python``) and a JupyterHub (``--jupyterhub``, ``jupyterhub_course``).
Everything is checked before anything is made (course id, exchange, sandbox, base
Python): a refused init leaves nothing behind. Where bubblewrap does not work it
exits 5 (``NO_SANDBOX``) unless asked for limits only (``--unsandboxed``).
Design notes: docs/internals.md, section autograder/distribute/course.py.
"""
from __future__ import annotations

import argparse
import math
import os
import pwd
import re
import shutil
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

from kinlib.assignment import ALL_FUNCTION_NAMES

from ..grader import sandbox_check, sandbox_kernel
from . import jupyterhub_course, preflight
from .nbgrader_course import course_environment, jupyter_data_dir, run_nbgrader, write_course_config
from .release import ASSIGNMENT, BONUS_ASSIGNMENT, REPO, STUDENT_FILES, STUDENT_LOCK

TERM = """# {course_id}: a term with nbgrader

Everything below runs in this folder (`cd {root}`), as the instructor.

1. Students:   `nbgrader db student add alice --last-name=... --first-name=...` (or `nbgrader db student import students.csv`)
2. Release:    `nbgrader release_assignment {workbook}` (and `{bonus}` for the bonus)
   Students fetch it in their own account: `nbgrader fetch_assignment {workbook} --course {course_id}`,
   and hand in the whole folder (notebooks and `my-answers/`): `nbgrader submit {workbook} --course {course_id}`.
   They need the workbook's `kinlib` installed (`pip install` the student release).
3. Collect:    `nbgrader collect {workbook}`
4. Pre-flight: `{python} -m autograder course preflight --assignment {workbook}`, right before autograde.
   nbgrader drops a student's whole workbook for one notebook it cannot take; this repairs what it
   can first: a damaged notebook (truncated, not JSON) is rebuilt from the release with the student's
   `my-answers/`, a copy of an older release is mapped onto the current one (answers by function,
   hand-graded answers by question id). Each original is kept beside it (`NAME.ipynb.original`) and
   the student's feedback says what happened. A student with nothing to recover is set aside
   (`submitted/STUDENT/{workbook}.not-autograded/`): not autograded, never a silent partial score.
   All of it is in `preflight.csv`: read it before exporting.
   Autograde:  `nbgrader autograde {workbook}` (each test cell runs the grader's cases, CPU budgets and
   all; the cell timeout is {timeout} s, from those budgets). The TA's CLI gives the same scores:
   `python -m autograder grade --by-student submitted --out grades` (one row per student; its table
   marks "unreadable notebook, answers from my-answers/" where it fell back to them).
5. Grade the questions by hand: `nbgrader formgrade` (or the Formgrader in JupyterLab).
6. Feedback:   `nbgrader generate_feedback {workbook}`, then `nbgrader release_feedback {workbook}`.
7. Export:     `nbgrader export --exporter=autograder.grader.nbgrader_export.WorkbookExport` (grades.csv;
   `--to FILE` for another name), and `python -m autograder summary grades` for the class. One row per
   student and assignment: `automatic_score` / `automatic_max_score` (the functions' test cells, 100 for
   the workbook, the CLI's and Gradescope's number) apart from `written_score` / `written_max_score` (the
   questions graded by hand; `written_score` stays empty while `written_to_grade` answers are left), and
   `late_submission_penalty`. nbgrader's plain `nbgrader export` adds the two parts into one number.

Run these as the account that ran `course init`: nbgrader refuses an exchange folder of the
course that it does not own.

## When the release changes after students fetched it

Edit `source/{workbook}/`, then regenerate and release again:
`nbgrader generate_assignment {workbook} --force` and `nbgrader release_assignment {workbook} --force`.
Tell the students to fetch it again (they keep `my-answers/`, which the new notebooks load). Those who
hand in their old copy anyway are not lost: the pre-flight (step 4) maps an old copy onto the current
release by answer function and question id, keeps the original, and lists it in `preflight.csv`.

## The autograde kernel

{kernel}

## The exchange on a shared server

Each student works in their own Unix account; nbgrader names a submission by the account that
ran `submit` (no student id is given anywhere), and `collect` warns ("cheating attempt?") when a
submission is not owned by the student it names. The exchange is `{exchange}`, set up as
nbgrader 0.9 makes and checks it:

{modes}

Every folder above it must be open to students (`o+x`){reach}. Students' nbgrader must know
where it is: copy `student_nbgrader_config.py` (`c.Exchange.root = ...`) to
`/etc/jupyter/nbgrader_config.py` (every account) or to each student's `~/.jupyter/`.
{student_python}
"""

KERNEL_SANDBOXED = """`nbgrader autograde` runs each notebook in the kernel `{name}` (`{kernelspec}`,
chosen by `nbgrader_config.py`): ipykernel inside bubblewrap, as the CLI grades, with no network,
the system read-only, a private /tmp and the submission's folder read-only{uid}: a student's code
cannot write your files or reach the network. The hidden test cells need the reference solutions
in that kernel, so the student's code can read them there: the CLI's grade (step 4) hides them
and is the one to trust for that. `nbgrader validate` and `generate_solution` run here use this
kernel too. `formgrade` and `generate_feedback` run no code, but show the students' outputs as
HTML in a browser (yours, for formgrade) as nbgrader renders them."""

KERNEL_LIMITS_ONLY = """LIMITS-ONLY: bubblewrap did not work here, and `course init` was asked for limits only
(`--unsandboxed` or KIN_SANDBOX=limits-only). `nbgrader autograde` runs each notebook in the kernel
`{name}` (`{kernelspec}`) as you, with resource limits only: a student's code can read and write
every file you can and use the network. To autograde in the sandbox, make the course again where
bubblewrap works (`course init` without --unsandboxed says what is missing)."""

STUDENT_PYTHON_MADE = """Students' Python: `{python}` (nbgrader, the workbook's packages and `kinlib`; every account
can run it). Put `{bin}` first on each student's PATH (e.g. `export PATH={bin}:$PATH` in
`/etc/profile.d/kinematics-workbook.sh`); they then run `jupyter lab`, `nbgrader fetch_assignment` and
`nbgrader submit` from it."""

STUDENT_PYTHON_TO_MAKE = """Students need a Python their accounts can run, with nbgrader and the workbook's `kinlib` (not one
under `/root`, as pyenv's default is). Make one (as root, a folder every account can reach):
`{command}`"""

# The Python every student account gets (make_student_python): the workbook's packages and
# nbgrader, for fetch and submit, exactly as locked (the student-accounts group of uv.lock).
SUGGESTED_STUDENT_PYTHON = Path("/opt/kinematics-workbook/python")
NO_SANDBOX = 5   # exit status of course init where bubblewrap does not work (the CLI's too)

# The exchange's folders and modes, as nbgrader 0.9's default exchange makes and
# checks them (nbgrader/exchange/default/release_assignment.py: ensure_root and
# init_dest; submit.py checks that inbound is writable, collect.py that it is readable).
EXCHANGE_MODES = {
    ".": (0o1777, "anyone may create in it (nbgrader requires rwx for all: `chmod ugo+rwx`); "
                  "sticky, so no student can rename or remove the course's folder"),
    "{course}": (0o755, "yours; students read it"),
    "{course}/outbound": (0o755, "the released assignments: students read and fetch them"),
    "{course}/inbound": (0o2733, "the submissions: a student creates theirs but can neither list "
                                 "nor read the others'; setgid, so they carry your group"),
}


def autograde_timeout(seed: int | None = None) -> int:
    """Seconds for nbgrader's per-cell timeout: the largest sum of one function's case
    budgets (CPU seconds, measured here), five times over for a busy machine, plus two
    minutes for the kernel's own calibration and start-up; a whole number of minutes."""
    from ..grader.budgets import budgets_for
    from ..grader.cases import DEFAULT_SEED
    budgets = budgets_for(ALL_FUNCTION_NAMES, DEFAULT_SEED if seed is None else seed)
    per_function = {}
    for case_id, budget in budgets.items():
        function = case_id.split("/", 1)[0]
        per_function[function] = per_function.get(function, 0.0) + budget.seconds
    return 60 * math.ceil((120 + 5 * max(per_function.values())) / 60)


def closed_folders(path) -> list[Path]:
    """The folders above ``path`` that other users cannot pass through (no ``o+x``)."""
    return [folder for folder in Path(path).resolve().parents if not folder.stat().st_mode & 0o001]


# nbgrader accepts any course id (it strips whitespace) and joins it to the exchange's
# path; ours: letters, digits, '.', '_', '-', starting with a letter or digit (so not
# "." or "..", not hidden, not read as an option), no "/" and no "+" (nbgrader's separator in
# the exchange's submission names).
COURSE_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")


def check_course_id(course_id: str) -> str:
    """``course_id`` if it is a safe nbgrader course id (``COURSE_ID``); else ValueError
    naming --course-id: the id becomes a folder of the exchange (``EXCHANGE/ID/inbound``),
    so ``../victim`` would reach outside it."""
    if not isinstance(course_id, str) or not COURSE_ID.fullmatch(course_id):
        raise ValueError(f"--course-id {course_id!r}: a course id is 1 to 100 letters, digits, '.', '_' "
                         "or '-', starting with a letter or digit (no '/', no '..'), "
                         "e.g. kinematics-workbook")
    return course_id


def _owner(path: Path) -> str:
    uid = path.lstat().st_uid
    try:
        return f"{pwd.getpwuid(uid).pw_name} (uid {uid})"
    except KeyError:
        return f"uid {uid}"


def check_exchange(exchange, course_id: str) -> Path:
    """The exchange's real path, once it is clear that ``setup_exchange`` may make it
    and its course folders there with EXCHANGE_MODES; nothing is made or changed here.

    What is safe: the exchange named by its own path (not a symlink, which could be
    pointed elsewhere later); an existing exchange root of someone else's only if it is
    root's and already open to all (rwx for everyone, as an admin makes
    /srv/nbgrader/exchange: course init never changes the mode of a folder that is not
    yours, root or not; another user could rename the course's folders in theirs); the
    course's folders in it (``ID``, ``ID/outbound``, ``ID/inbound``) new, or real folders
    (not symlinks) of yours: a folder someone else made there (anyone may create in an
    exchange) would give them the course's releases and submissions.

    Raises
    ------
    ValueError
        Naming --exchange or --course-id, the path, and what to do.
    """
    given = Path(exchange).expanduser().absolute()
    if given.is_symlink():
        raise ValueError(f"--exchange {given}: a symlink (to {os.readlink(given)}); give the folder "
                         "itself, so that the course's config names it")
    exchange = given.resolve()
    me = os.geteuid()
    for relative, (mode, why) in EXCHANGE_MODES.items():
        path = exchange / relative.format(course=check_course_id(course_id))
        if not os.path.lexists(path):
            continue
        if path.is_symlink() or not path.is_dir():
            what = "a symlink" if path.is_symlink() else "not a folder"
            raise ValueError(f"--exchange {exchange}: {path} is {what}; nbgrader's exchange needs a "
                             "folder of its own there")
        have, owner = stat.S_IMODE(path.stat().st_mode), path.stat().st_uid
        if owner == me:   # yours: setup_exchange may set its mode
            continue
        if relative == "." and owner != 0:   # the owner of a folder may rename anything in it
            raise ValueError(f"--exchange {exchange}: it belongs to {_owner(path)}, who could remove or "
                             "replace the course's folders in it; use an exchange of yours or root's "
                             "(as root: mkdir -p /srv/nbgrader/exchange && chmod 1777 /srv/nbgrader/exchange)")
        if relative == ".":
            if have & 0o777 != 0o777:
                raise ValueError(f"--exchange {exchange}: nbgrader's exchange needs mode {mode:o} here "
                                 f"({why}), it has {have:o} and belongs to {_owner(path)}; its owner "
                                 f"can run: chmod {mode:o} {path}")
            continue
        raise ValueError(f"--course-id {course_id}: {path} already exists and belongs to {_owner(path)}, "
                         "not you: the course's folder in the exchange must be yours (if it is another "
                         "course's, choose another --course-id; if no one should have made it, remove it)")
    return exchange


def setup_exchange(exchange, course_id: str) -> Path:
    """Make ``exchange`` (and the course's folders in it) with EXCHANGE_MODES; returns it.

    ``check_exchange`` first (ValueError when it is not safe, before anything is
    made). An exchange root made by someone else (``/srv/nbgrader/exchange`` by an
    admin) is kept if it is open to all (rwx for everyone, the sticky bit
    optional); otherwise RuntimeError says what to run.
    """
    exchange = check_exchange(exchange, course_id)
    exchange.mkdir(parents=True, exist_ok=True)
    for relative, (mode, why) in EXCHANGE_MODES.items():
        path = exchange / relative.format(course=course_id)
        path.mkdir(exist_ok=True)
        have = stat.S_IMODE(path.stat().st_mode)
        if have == mode or (relative == "." and have & 0o777 == 0o777):
            continue
        try:
            os.chmod(path, mode)   # mkdir's mode is cut by the umask, chmod's is not
        except PermissionError as error:
            raise RuntimeError(f"{path}: nbgrader's exchange needs mode {mode:o} here ({why}), "
                               f"it has {have:o}; its owner can run: chmod {mode:o} {path}") from error
    return exchange


def student_packages() -> dict[str, str]:
    """``{name: version}`` the students' Python gets besides kinlib on this Python
    (``STUDENT_LOCK``: the release's packages and nbgrader, pinned by the lock)."""
    from packaging.markers import Marker

    packages = {}
    for line in STUDENT_LOCK.read_text().splitlines():
        if not line or line[0] in " #\t-":
            continue
        requirement, _, marker = line.rstrip(" \\").partition(";")
        if marker.strip() and not Marker(marker.strip()).evaluate():
            continue
        name, _, version = requirement.strip().partition("==")
        packages[name] = version
    return packages


def _python_prefixes(python: Path) -> tuple[tuple[int, int], list[Path]]:
    """``((major, minor), [real executable, sys.prefix, sys.base_prefix])`` of the Python ``python``."""
    done = subprocess.run([str(python), "-c", "import os, sys; print(*sys.version_info[:2]); "
                           "print(os.path.realpath(sys.executable)); print(sys.prefix); print(sys.base_prefix)"],
                          capture_output=True, text=True, timeout=60)
    if done.returncode != 0:
        raise RuntimeError(f"{python}: could not run it ({done.stderr.strip()[-300:]})")
    version, *paths = done.stdout.splitlines()
    major, minor = map(int, version.split())
    return (major, minor), [Path(path) for path in paths]


def open_python(base_python=None) -> Path:
    """A Python >= 3.11 that every account can run: ``base_python``, else this one's base,
    else ``python3`` on PATH, else ``/usr/bin/python3``: the first with no closed folder
    (no ``o+x``) above its executable or its installation.

    Raises
    ------
    RuntimeError
        Naming each Python tried and the folder that closed it, and what to do.
    """
    candidates = ([Path(base_python)] if base_python is not None else
                  [Path(getattr(sys, "_base_executable", sys.executable)),
                   *(Path(found) for found in [shutil.which("python3")] if found),
                   Path("/usr/bin/python3")])
    why = []
    for python in dict.fromkeys(candidates):
        if not python.exists():
            why.append(f"{python}: not found")
            continue
        version, paths = _python_prefixes(python)
        closed = sorted({str(folder) for path in [python, *paths] for folder in closed_folders(path)})
        if version < (3, 11):
            why.append(f"{python}: Python {version[0]}.{version[1]}, the workbook needs 3.11 or newer")
        elif closed:
            why.append(f"{python}: under {', '.join(closed)}, which other accounts cannot enter")
        else:
            return python
    raise RuntimeError("no Python that every student account can run: " + "; ".join(why) +
                       ". Install one for everyone (e.g. apt-get install python3 python3-venv) "
                       "or name one with --base-python")


def make_student_python(target, base_python=None) -> Path:
    """A venv in ``target`` that every student account can run; returns its ``bin/python``.

    It is made from ``open_python(base_python)`` (a venv's ``bin/python`` is a link to its
    base Python, so the base must be reachable too), gets ``STUDENT_LOCK`` and the
    workbook's ``kinlib`` (a copy of ``kinlib/`` installed with the release's pyproject,
    so no ``autograder``), and is then opened to all: folders 755, files readable by all.

    Parameters
    ----------
    target : str or Path
        The venv's folder (e.g. /opt/kinematics-workbook/python); made if missing, must
        not hold anything else than a previous student Python.
    base_python : str or Path or None
        The Python to build it on (default: see ``open_python``).

    Raises
    ------
    RuntimeError
        If no suitable base Python exists, a folder above ``target`` is closed to other
        accounts, ``target`` holds something else, or pip fails (its output's tail).
    """
    target = Path(target).expanduser().resolve()
    if target.exists() and any(target.iterdir()) and not (target / "pyvenv.cfg").is_file():
        raise RuntimeError(f"--student-python {target}: the folder exists and is not a venv; "
                           "give an empty or new folder")
    python = open_python(base_python)
    subprocess.run([str(python), "-m", "venv", "--clear", str(target)], check=True,
                   capture_output=True, text=True, timeout=600)
    venv_python = target / "bin" / "python"

    def pip(*arguments):
        done = subprocess.run([str(venv_python), "-m", "pip", "install", "--quiet", *arguments],
                              capture_output=True, text=True, timeout=1800)
        if done.returncode != 0:
            raise RuntimeError(f"--student-python {target}: pip install {' '.join(arguments)} failed:\n"
                               f"{done.stderr[-3000:]}")

    pip("--require-hashes", "--no-deps", "-r", str(STUDENT_LOCK))   # the lock, nothing resolved
    with tempfile.TemporaryDirectory(prefix="kinlib-student-") as stage:
        shutil.copytree(REPO / "kinlib", Path(stage) / "kinlib",
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        shutil.copy(STUDENT_FILES / "pyproject.toml", Path(stage) / "pyproject.toml")
        pip("--no-deps", "--no-build-isolation", stage)   # with the lock's setuptools
    open_to_all(target)
    closed = closed_folders(target)
    if closed:
        raise RuntimeError(f"--student-python {target}: made, but other accounts cannot pass through "
                           f"{', '.join(map(str, closed))} (chmod o+x them, or choose another folder)")
    return venv_python


def open_to_all(folder: Path):
    """Folders 755 and files readable by all (executable by all where their owner may run them)."""
    for path in [folder, *folder.rglob("*")]:
        if path.is_symlink():
            continue
        mode = stat.S_IMODE(path.stat().st_mode)
        wanted = (mode | 0o755) if path.is_dir() else (mode | 0o444 | (0o111 if mode & 0o100 else 0))
        if wanted != mode:
            os.chmod(path, wanted)


def init_course(root, course_id: str = "kinematics-workbook", timeout: int | None = None,
                exchange=None, student_python=None, base_python=None,
                unsandboxed: bool = False, jupyterhub: bool = False) -> Path:
    """Make ``root`` an nbgrader course for the workbook, its exchange in ``exchange``
    (default ``root/exchange``), its autograde kernel sandboxed (``sandbox_kernel``;
    ``unsandboxed`` or KIN_SANDBOX=limits-only: resource limits only) and, when
    ``student_python`` is given, a Python for the students' accounts there
    (``make_student_python``); see the module's docstring.

    Everything is checked before anything is made, so a refused init leaves nothing
    behind: ValueError for a bad ``course_id`` (naming --course-id) or an unsafe
    ``exchange`` (``check_exchange``), FileExistsError for a course already there,
    SandboxUnavailable where bubblewrap does not work and limits-only was not asked for,
    RuntimeError for a missing base Python.
    """
    check_course_id(course_id)
    root = Path(root).expanduser().resolve()
    if root.exists() and not root.is_dir():
        raise ValueError(f"{root}: not a folder; give a new or empty folder for the course")
    if (root / "nbgrader_config.py").exists():
        raise FileExistsError(f"{root}: already a course (nbgrader_config.py is there)")
    exchange = check_exchange(root / "exchange" if exchange is None else exchange, course_id)
    mode = sandbox_kernel.mode_for(unsandboxed)
    sandbox_kernel.check_ipc_prefix(sandbox_kernel.ipc_prefix(root))
    if student_python is not None:
        open_python(base_python)   # a missing base Python stops it before anything is made
    timeout = autograde_timeout() if timeout is None else int(timeout)
    root.mkdir(parents=True, exist_ok=True)
    exchange = setup_exchange(exchange, course_id)
    sandbox_kernel.install_kernelspec(jupyter_data_dir(root) / "kernels", mode)
    sandbox_kernel.ipc_prefix(root).parent.mkdir(parents=True, exist_ok=True)
    write_course_config(root, course_id, timeout=timeout, exchange=exchange,
                        kernel_config=sandbox_kernel.config_lines(jupyter_data_dir(root),
                                                                  sandbox_kernel.ipc_prefix(root)))
    (root / "student_nbgrader_config.py").write_text(
        "# Students' nbgrader: where the course's exchange is (see README.md).\n"
        f"c = get_config()\nc.Exchange.root = {str(exchange)!r}\n")
    env = course_environment(root)
    for assignment, folder in ((ASSIGNMENT, "source"), (BONUS_ASSIGNMENT, "bonus")):
        target = root / "source" / assignment
        target.mkdir(parents=True)
        for notebook in sorted((REPO / "notebooks" / folder).glob("*.ipynb")):
            shutil.copy(notebook, target / notebook.name)
    # One command for both (the assignment id is a glob; source/ holds just these two),
    # which also adds them to the gradebook (GenerateAssignment.create_assignment):
    # each nbgrader command costs about 3 s of CPU to start.
    run_nbgrader(["generate_assignment", "*", "--force"], root, env)
    made = sorted(path.name for path in (root / "release").iterdir())
    if made != sorted((ASSIGNMENT, BONUS_ASSIGNMENT)):
        raise RuntimeError(f"{root / 'release'}: nbgrader generated {made}, "
                           f"not {ASSIGNMENT} and {BONUS_ASSIGNMENT}")
    if student_python is not None:
        student_python = make_student_python(student_python, base_python)
    if jupyterhub:   # DIR/jupyterhub/ and DIR/kubernetes/ (jupyterhub_course)
        jupyterhub_course.write_hub_files(root, course_id, exchange, student_python or
                                          SUGGESTED_STUDENT_PYTHON / "bin" / "python")
    (root / "README.md").write_text(term_readme(root, course_id, timeout, exchange, student_python,
                                                 mode, jupyterhub))
    return root


def term_readme(root: Path, course_id: str, timeout: int, exchange: Path,
                student_python: Path | None = None, mode: str = "bubblewrap",
                jupyterhub: bool = False) -> str:
    """The course's README.md: TERM with this course's names, modes, paths, students' Python
    and its autograde kernel's ``mode`` (``sandbox_kernel.MODES``); with ``jupyterhub``, the
    section on starting the hub (``jupyterhub_course.readme_section``)."""
    modes = "\n".join(f"- `{exchange / relative.format(course=course_id)}` mode {mode:o}: {why}"
                      for relative, (mode, why) in EXCHANGE_MODES.items())
    closed = closed_folders(exchange)
    reach = (f"; here {', '.join(map(str, closed))} {'is' if len(closed) == 1 else 'are'} not, so only "
             "this account can use it (`--exchange /srv/nbgrader/exchange` for a shared one)"
             if closed else "")
    python = (STUDENT_PYTHON_MADE.format(python=student_python, bin=student_python.parent)
              if student_python is not None else
              STUDENT_PYTHON_TO_MAKE.format(command=student_python_command()))
    kernel = (KERNEL_SANDBOXED if mode == "bubblewrap" else KERNEL_LIMITS_ONLY).format(
        name=sandbox_kernel.KERNEL_NAME,
        uid=" and, as root, as a uid of its own" if os.geteuid() == 0 else "",
        kernelspec=jupyter_data_dir(root) / "kernels" / sandbox_kernel.KERNEL_NAME / "kernel.json")
    hub = ("\n" + jupyterhub_course.readme_section(root, course_id, student_python or
                                                   SUGGESTED_STUDENT_PYTHON / "bin" / "python")
           if jupyterhub else "")
    return TERM.format(course_id=course_id, root=root, workbook=ASSIGNMENT, bonus=BONUS_ASSIGNMENT,
                       python=sys.executable,
                       timeout=timeout, exchange=exchange, modes=modes, reach=reach,
                       student_python=python, kernel=kernel) + hub


def student_python_command(target: Path = SUGGESTED_STUDENT_PYTHON) -> str:
    """The one command that makes the students' Python in ``target``."""
    return f"{sys.executable} -m autograder course student-python {target}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m autograder course", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    init = commands.add_parser("init", help="make DIR an nbgrader course for the workbook")
    init.add_argument("dir", metavar="DIR", type=Path)
    init.add_argument("--course-id", default="kinematics-workbook",
                      help="nbgrader's course id: letters, digits, '.', '_', '-' (default "
                           "kinematics-workbook)")
    init.add_argument("--timeout", type=int, default=None,
                      help="autograde cell timeout in seconds (default: from the grader's budgets)")
    init.add_argument("--exchange", type=Path, default=None,
                      help="nbgrader's exchange (default DIR/exchange; on a shared server e.g. "
                           "/srv/nbgrader/exchange, see the course's README)")
    init.add_argument("--student-python", metavar="PYDIR", type=Path,
                      default=os.environ.get("STUDENT_PYTHON") or None,
                      help="also make a Python every student account can run, a venv in PYDIR "
                           "(default: $STUDENT_PYTHON, set by `make course STUDENT_PYTHON=PYDIR`; "
                           "none when unset: the command that makes one is printed)")
    init.add_argument("--base-python", metavar="PYTHON", type=Path, default=None,
                      help="the Python the students' venv is built on (default: the first of this "
                           "Python, python3, /usr/bin/python3 that every account can run)")
    init.add_argument("--unsandboxed", action="store_true",
                      help="where bubblewrap does not work: autograde with resource limits only "
                           "(as KIN_SANDBOX=limits-only; the course's README says so)")
    init.add_argument("--jupyterhub", action="store_true",
                      help="also write DIR/jupyterhub/ (a JupyterHub for this server, the formgrader "
                           "as its service) and DIR/kubernetes/ (Zero to JupyterHub values, image)")
    made = commands.add_parser("student-python",
                               help="make PYDIR a Python every student account can run (a venv with "
                                    "nbgrader, the workbook's packages and kinlib, mode 755)")
    made.add_argument("pydir", metavar="PYDIR", type=Path)
    made.add_argument("--base-python", metavar="PYTHON", type=Path, default=None,
                      help="the Python to build it on (default: as for course init)")
    commands.add_parser("preflight", add_help=False,
                        help="before nbgrader autograde: repair or set aside submitted notebooks "
                             "nbgrader cannot take (preflight --help)")
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["preflight"]:   # it parses its own options (and --help)
        return preflight.main(argv[1:])
    args = parser.parse_args(argv)
    if args.command == "student-python":
        try:
            python = make_student_python(args.pydir, args.base_python)
        except RuntimeError as error:
            print(f"error: {error}", file=sys.stderr)
            return 2
        print(f"students' Python ready: {python} (put {python.parent} first on their PATH)")
        return 0
    try:
        root = init_course(args.dir, args.course_id, args.timeout, args.exchange,
                           args.student_python, args.base_python, args.unsandboxed, args.jupyterhub)
    except sandbox_check.SandboxUnavailable as error:   # as the CLI's grade: fail closed
        print(f"error: no course made: nbgrader's autograde kernel needs the sandbox: {error}",
              file=sys.stderr)
        return NO_SANDBOX
    except (FileExistsError, ValueError, RuntimeError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    if sandbox_kernel.mode_for(args.unsandboxed) == "limits-only":
        print(f"warning: {sandbox_check.LIMITS_ONLY_NOTICE}: nbgrader autograde runs students' code "
              "as you, with resource limits only (see the course's README)", file=sys.stderr)
    exchange = (root / "exchange") if args.exchange is None else args.exchange.resolve()
    for folder in closed_folders(exchange):
        print(f"warning: other users cannot pass through {folder}, so students cannot reach the "
              f"exchange {exchange} (chmod o+x {folder}, or --exchange elsewhere)", file=sys.stderr)
    if args.student_python is None:
        print(f"students' accounts need a Python they can run; make one with: {student_python_command()}")
    else:
        print(f"students' Python: {args.student_python.resolve() / 'bin' / 'python'}")
    print(f"course ready in {root}; see {root / 'README.md'} for the term's commands")
    return 0
