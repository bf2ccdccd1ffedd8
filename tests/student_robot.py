"""A student who fills in the released workbook by hand, as tests/workbook/test_student_robot.py uses it.

The answers come from tests/submissions/base_solution.py (and bonus/base.py),
an independent correct solution, never from autograder.reference. Each
answer cell gets what a student would type: the imports and constants the
function needs, ``@student`` and the function, plus a ``print`` to see it
ran. The notebooks are then run in order in a real kernel (nbclient) in the
bundle's own ``notebooks/`` folder, so ``my-answers/`` is written by the
notebooks themselves, and saved the way Jupyter saves them (outputs,
execution counts, a ``.ipynb_checkpoints/`` copy). Untidy but ordinary
extras: a scratch cell that uses a demo variable, and one that raises.

For nbgrader's exchange each student also gets a Unix account of their own
(``make_accounts``, ``as_student``, ``remove_accounts``; root only), running the
students' Python that ``course init --student-python`` makes.
"""
from __future__ import annotations

import ast
import os
import pwd
import secrets
import shutil
import subprocess
from pathlib import Path

import nbformat
from nbclient import NotebookClient

SUBMISSIONS = Path(__file__).resolve().parent / "submissions"
# What a student might add: cells after a demo cell that use its variables, and a mistake.
SCRATCH = {   # notebook -> (after the cell whose source contains, the scratch cell)
    "02-bones-and-euler-angles": ("load_answers(", "DEG = np.pi / 180   # my own constant, used in my answer"),
    "04-keyframes": ('arm = bundled_rig("robot-arm")', "print(len(arm.skeleton), 'bones in the arm')"),
    "06-ik-energy-and-jacobian": ("lamp = bundled_rig(\"desk-lamp\")",
                                  "effectors = lamp.ik_constraints\nprint(effectors)"),
    "07-ik-solver": (None, "1 / 0   # a scratch cell with a mistake"),
}
ERROR_CELL = SCRATCH["07-ik-solver"][1]


def answer_sources(path: Path) -> dict[str, str]:
    """``{function: answer cell text}`` from a solution module: its imports and
    constants, then ``@student`` and the function (nested helpers stay inside)."""
    text = path.read_text()
    tree = ast.parse(text)
    preamble = [ast.get_source_segment(text, node) for node in tree.body
                if isinstance(node, (ast.Import, ast.ImportFrom, ast.Assign))]
    answers = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            answers[node.name] = "\n".join(preamble + ["", "", "@student",
                                                       ast.get_source_segment(text, node),
                                                       f'print("{node.name}: written")'])
    return answers


def correct_answers() -> dict[str, str]:
    answers = answer_sources(SUBMISSIONS / "base_solution.py")
    # The Euler answer uses a constant from a cell of the student's own (SCRATCH).
    euler = answers["euler_angles_to_transform"]
    answers["euler_angles_to_transform"] = euler.replace("[math.radians(a) for a in angles]",
                                                         "[a * DEG for a in angles]")
    assert answers["euler_angles_to_transform"] != euler
    answers.update(answer_sources(SUBMISSIONS / "bonus" / "base.py"))
    return answers


def notebooks_of(bundle: Path) -> list[Path]:
    """The released notebooks in the order a student works through them (bonus last)."""
    folder = bundle / "notebooks"
    return sorted(folder.glob("*.ipynb")) + sorted((folder / "bonus").glob("*.ipynb"))


def fill_in(path: Path, answers: dict[str, str]):
    """Write the answers into the answer cells of one released notebook, add the scratch cells."""
    notebook = nbformat.read(path, as_version=4)
    checkpoint = path.parent / ".ipynb_checkpoints" / f"{path.stem}-checkpoint.ipynb"
    checkpoint.parent.mkdir(exist_ok=True)
    shutil.copy(path, checkpoint)   # Jupyter's autosave copy, here of the untouched release
    for cell in notebook.cells:
        grade_id = cell.metadata.get("nbgrader", {}).get("grade_id", "")
        if grade_id.startswith("answer-") and grade_id[len("answer-"):] in answers:
            cell.source = answers[grade_id[len("answer-"):]]
    after, scratch = SCRATCH.get(path.stem, (None, None))
    if scratch is not None:
        position = len(notebook.cells)
        if after is not None:
            position = 1 + next(k for k, c in enumerate(notebook.cells) if after in c.source)
        notebook.cells.insert(position, nbformat.v4.new_code_cell(scratch))
    nbformat.write(notebook, path)


def run_in_kernel(path: Path, bundle: Path, timeout: int = 600) -> list[tuple[str, str]]:
    """Run a notebook top to bottom in a fresh kernel in its own folder (errors do not
    stop it, as "Run All" with a scratch error would not stop a student who reruns the
    rest) and save it with its outputs. Returns ``(source, error)`` of each cell that raised."""
    notebook = nbformat.read(path, as_version=4)
    env = dict(os.environ, PYTHONPATH=str(bundle),   # the bundle's kinlib, not the repo's
               MPLBACKEND="Agg")
    env.pop("KINLIB_ANSWERS", None)      # answers go to notebooks/my-answers, as for a student
    # The kernel's environment is passed to it, not set in os.environ: other threads
    # of the robot start processes meanwhile.
    NotebookClient(notebook, timeout=timeout, kernel_name="python3", allow_errors=True,
                   resources={"metadata": {"path": str(path.parent)}}).execute(env=env)
    nbformat.write(notebook, path)
    return [(cell.source, f"{output.ename}: {output.evalue}")
            for cell in notebook.cells if cell.cell_type == "code"
            for output in cell.get("outputs", []) if output.output_type == "error"]


def work_through(bundle: Path, answers: dict[str, str]) -> dict[str, list[tuple[str, str]]]:
    """Fill in and run every notebook in order; ``{notebook: [(source, error) of cells that raised]}``."""
    errors = {}
    for path in notebooks_of(bundle):
        fill_in(path, answers)
        errors[path.stem] = run_in_kernel(path, bundle)
    return errors


# ---- students with Unix accounts of their own (nbgrader's exchange) ---------------

def make_accounts(roles, home_root: Path) -> dict[str, str]:
    """``{role: user}``: a Unix account per role (``useradd``, as root), named
    ``ROLE-TOKEN`` so that parallel runs do not collide, home in ``home_root``.
    On failure the accounts made so far are removed and the error raised."""
    token = secrets.token_hex(3)
    users = {}
    try:
        for role in roles:
            user = f"{role}-{token}"
            subprocess.run(["useradd", "--create-home", "--home-dir", str(home_root / user),
                            "--user-group", "--shell", "/bin/sh", user],
                           check=True, capture_output=True, text=True, timeout=60)
            users[role] = user
    except BaseException:
        remove_accounts(users.values())
        raise
    return users


def remove_accounts(users) -> list[str]:
    """``userdel --remove`` each user (home and group too); returns those still there."""
    left = []
    for user in users:
        subprocess.run(["userdel", "--remove", user], capture_output=True, text=True, timeout=60)
        try:
            pwd.getpwnam(user)
            left.append(user)
        except KeyError:
            pass
    return left


def as_student(user: str, command: list[str], cwd: Path, python_bin: Path,
               timeout: int = 600) -> subprocess.CompletedProcess:
    """Run ``command`` as ``user`` (setpriv: their uid, gid and groups) with a login's
    environment: their HOME, USER and LOGNAME, and PATH with ``python_bin`` (the ``bin/`` of
    the students' Python that ``course init --student-python`` made) before the system's.
    Nothing of the grader's own Python is on it: a student account could not run that one."""
    account = pwd.getpwnam(user)
    env = {"HOME": account.pw_dir, "USER": user, "LOGNAME": user, "SHELL": account.pw_shell,
           "PATH": os.pathsep.join([str(python_bin), "/usr/local/bin", "/usr/bin", "/bin"]),
           "LANG": "C.UTF-8"}
    switch = ["setpriv", f"--reuid={account.pw_uid}", f"--regid={account.pw_gid}", "--init-groups", "--"]
    return subprocess.run(switch + command, cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)


def give_to(path: Path, user: str):
    """Make ``user`` own ``path`` and everything in it (what they saved is theirs)."""
    account = pwd.getpwnam(user)
    for folder, _, files in os.walk(path):
        os.chown(folder, account.pw_uid, account.pw_gid)
        for name in files:
            os.chown(os.path.join(folder, name), account.pw_uid, account.pw_gid)
