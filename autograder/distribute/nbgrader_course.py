"""A self-contained nbgrader course folder: config, environment, commands.

Used by ``make release`` (generate_assignment on the workbook) and by the
tests that run nbgrader for real. Everything nbgrader and Jupyter write
(database, exchange, config, runtime files) stays inside the course folder.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def nbgrader_command() -> list[str]:
    script = Path(sys.executable).with_name("nbgrader")
    return [str(script)] if script.exists() else [sys.executable, "-m", "nbgrader"]


def scripts_path() -> str:
    """PATH with this interpreter's scripts first (nbgrader runs ``alembic`` from PATH)."""
    return os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])


def jupyter_data_dir(root: Path) -> Path:
    """The course's Jupyter data folder (its ``kernels/`` holds the sandboxed
    autograde kernel that ``course init`` installs)."""
    return Path(root) / "home" / "jupyter-data"


def course_environment(root: Path) -> dict:
    """os.environ with HOME, Jupyter, IPython and matplotlib state under ``root/home``."""
    env = dict(os.environ)
    for name, folder in (("HOME", "home"), ("JUPYTER_CONFIG_DIR", "home/jupyter-config"),
                         ("JUPYTER_DATA_DIR", jupyter_data_dir(root).relative_to(root)),
                         ("JUPYTER_RUNTIME_DIR", "home/jupyter-runtime"),
                         ("IPYTHONDIR", "home/ipython"), ("MPLCONFIGDIR", "home/mpl"),
                         ("XDG_CACHE_HOME", "home/.cache")):
        (root / folder).mkdir(parents=True, exist_ok=True)
        env[name] = str(root / folder)
    env.pop("JUPYTER_PATH", None)
    env.pop("JUPYTER_CONFIG_PATH", None)
    env["MPLBACKEND"] = "Agg"
    env["PATH"] = scripts_path()
    return env


def write_course_config(root: Path, course_id: str, timeout: int = 120, exchange: Path | None = None,
                        kernel_config: str = ""):
    """nbgrader_config.py for a course in ``root``, its exchange in ``exchange``
    (default ``root/exchange``, made here); ``kernel_config``: lines that choose the
    autograde kernel (``sandbox_kernel.config_lines``; none: the notebooks' own).
    Autograde puts the grader's call into each test cell
    (``nbgrader_test_cells.config_lines``)."""
    from ..grader.nbgrader_test_cells import config_lines
    if exchange is None:
        exchange = root / "exchange"
        exchange.mkdir(parents=True, exist_ok=True)
    (root / "nbgrader_config.py").write_text(
        "c = get_config()\n"
        f"c.CourseDirectory.course_id = {course_id!r}\n"
        f"c.CourseDirectory.root = {str(root)!r}\n"
        f"c.CourseDirectory.db_url = {'sqlite:///' + str(root / 'gradebook.db')!r}\n"
        f"c.Exchange.root = {str(exchange)!r}\n"
        f"c.Execute.timeout = {int(timeout)}\n" + config_lines() + kernel_config)


def run_nbgrader(arguments: list[str], root: Path, env: dict | None = None,
                 timeout: int = 600) -> subprocess.CompletedProcess:
    """Run ``nbgrader ARGUMENTS`` in the course; raise RuntimeError with its output if it fails."""
    done = subprocess.run(nbgrader_command() + arguments, cwd=root,
                          env=env or course_environment(root), capture_output=True,
                          text=True, timeout=timeout)
    if done.returncode != 0:
        raise RuntimeError(f"nbgrader {' '.join(arguments)} failed:\n{done.stdout}\n{done.stderr}")
    return done
