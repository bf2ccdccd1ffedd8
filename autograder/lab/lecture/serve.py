"""Serve the lecture: ``make demo`` (Voila) and ``make demo-lab`` (JupyterLab), both on localhost.

::

    python -m autograder.lab.lecture.serve voila [--port 8866]   # notebooks/demo/lecture.ipynb, no code
    python -m autograder.lab.lecture.serve lab [--port 8888]     # notebooks/demo/demo.ipynb in Lab

Voila runs with a preheated kernel (``VOILA_OPTIONS``), one kernel per open
page, shut down when its page goes (``autograder.lab.voila_kernels``).
The Lab gets a private, temporary Jupyter config (``lab_config_dir``) without
nbgrader's menus and the news pop-up; the lecturer's own settings still win.
``voila_command`` and ``lab_command`` build the commands ``main`` runs.

Design notes: docs/internals.md, section autograder/lab/lecture/serve.py.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
LECTURE = REPO / "notebooks" / "demo" / "lecture.ipynb"
DEMO = REPO / "notebooks" / "demo" / "demo.ipynb"
CULL_IDLE_S = 120
CULL_INTERVAL_S = 30
VOILA_DENYLIST = ["@jupyter/nbgrader", "@jupyter-notebook/lab-extension"]
"""Lab extensions that throw in Voila (they expect JupyterLab's shell)."""
VOILA_OPTIONS = [
    "--VoilaConfiguration.preheat_kernel=True",
    "--VoilaConfiguration.default_pool_size=1",
    "--Voila.kernel_websocket_connection_class=autograder.lab.voila_kernels.PageKernelConnection",
    f"--MappingKernelManager.cull_idle_timeout={CULL_IDLE_S}",
    f"--MappingKernelManager.cull_interval={CULL_INTERVAL_S}",
    "--MappingKernelManager.cull_connected=False",
    # After a cell's reply, wait this long for its outputs (nbclient's default is 4 s; on a
    # busy machine the widgets' display messages came later and the page stayed empty).
    "--VoilaExecutor.iopub_timeout=120",
    *(f"--VoilaConfiguration.extension_denylist={name}" for name in VOILA_DENYLIST),
]
NBGRADER_LAB_EXTENSIONS = ["@jupyter/nbgrader"]
NBGRADER_SERVER_EXTENSIONS = [f"nbgrader.server_extensions.{name}" for name in
                              ("formgrader", "validate_assignment", "assignment_list", "course_list")]
"""As nbgrader enables them (sys.prefix/etc/jupyter/jupyter_server_config.d/nbgrader.json)."""
LAB_OVERRIDES = {"@jupyterlab/apputils-extension:notification": {"fetchNews": "false",
                                                                  "checkForUpdates": False}}
"""JupyterLab settings defaults of the lecturer's Lab: no news pop-up, no update check."""


def voila_command(notebook: Path = LECTURE, port: int = 8866) -> list[str]:
    """The ``voila`` command line of ``make demo`` (run it from the notebook's folder)."""
    return [str(Path(sys.executable).parent / "voila"), str(Path(notebook).name), "--no-browser",
            "--Voila.ip=127.0.0.1", f"--Voila.port={port}", *VOILA_OPTIONS]


def _environment_overrides() -> dict:
    """The overrides.json of the environment's JupyterLab (``<app dir>/settings``), or {}."""
    try:
        from jupyterlab.commands import get_app_dir
    except ImportError:
        return {}
    path = Path(get_app_dir()) / "settings" / "overrides.json"
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def lab_config_dir(folder: Path) -> Path:
    """Write a Jupyter config folder that hides nbgrader and the news pop-up from
    JupyterLab (see the module docstring); returns it.

    Files: ``labconfig/page_config.json``, ``jupyter_server_config.json`` and
    ``labconfig/overrides.json`` (JupyterLab's ``app_settings_dir``).
    """
    folder = Path(folder)
    (folder / "labconfig").mkdir(parents=True, exist_ok=True)
    (folder / "labconfig" / "page_config.json").write_text(json.dumps(
        {"disabledExtensions": {name: True for name in NBGRADER_LAB_EXTENSIONS}}, indent=1))
    overrides = _environment_overrides()
    for plugin, values in LAB_OVERRIDES.items():
        overrides.setdefault(plugin, {}).update(values)
    (folder / "labconfig" / "overrides.json").write_text(json.dumps(overrides, indent=1))
    (folder / "jupyter_server_config.json").write_text(json.dumps(
        {"ServerApp": {"jpserver_extensions": {name: False for name in NBGRADER_SERVER_EXTENSIONS}},
         "LabApp": {"app_settings_dir": str(folder / "labconfig")}},
        indent=1))
    return folder


def lab_command(port: int = 8888, notebook: Path = DEMO, root: Path = REPO / "notebooks") -> list[str]:
    """The ``jupyter lab`` command line of ``make demo-lab``.

    ``root`` is Lab's root folder (a copy of notebooks/ in the tests); ``notebook``
    is opened at its place relative to notebooks/ (``demo/demo.ipynb``).
    """
    command = [str(Path(sys.executable).parent / "jupyter"), "lab", "--ServerApp.ip=127.0.0.1",
               f"--ServerApp.port={port}", f"--ServerApp.root_dir={root}",
               str(Path(notebook).relative_to(REPO / "notebooks"))]
    if os.getuid() == 0:
        command.append("--allow-root")
    return command


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=("voila", "lab"))
    parser.add_argument("--port", type=int, default=None)
    args = parser.parse_args(argv)
    if args.what == "voila":
        os.chdir(LECTURE.parent)
        command = voila_command(LECTURE, args.port or 8866)
    else:
        config = lab_config_dir(Path(tempfile.mkdtemp(prefix="kinlib-lecture-lab-")))
        os.environ["JUPYTER_CONFIG_DIR"] = str(config)
        os.chdir(REPO / "notebooks")
        command = lab_command(args.port or 8888)
    print(" ".join(command), flush=True)
    os.execv(command[0], command)


if __name__ == "__main__":
    sys.exit(main())
