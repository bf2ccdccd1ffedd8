"""JupyterServer: a JupyterLab (or Voila) server for browser tests, in its own dirs.

The server runs on a free localhost port with a random token. HOME, XDG and
every JUPYTER_* / IPython / matplotlib directory point into ``state_dir``,
so neither the user's settings nor earlier runs leak in, and nothing is
written outside it. JupyterLab gets user settings that make it testable:
notebook ``windowingMode: "none"`` (Lab 4 otherwise leaves off-screen cells
out of the page) and no news fetching (there is no network).

::

    server = JupyterServer.lab(root_dir, state_dir, env={"KINLIB_ANSWERS": ...})
    server.url("lab/tree/x.ipynb")     # with ?token=...
    server.stop()                      # shuts kernels down, then the server
"""
from __future__ import annotations

import json
import os
import secrets
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

JUPYTER = Path(sys.executable).parent / "jupyter"
START_TIMEOUT = 90.0
"""Seconds a server may take to answer its first request (2 busy cores: be generous)."""

LAB_USER_SETTINGS = {
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {
        "fetchNews": "false", "checkForUpdates": False},
}
VOILA_DENYLIST = ["@jupyter/nbgrader", "@jupyter-notebook/lab-extension"]
"""Lab extensions that throw in Voila (they expect JupyterLab's shell)."""


def free_port() -> int:
    """A localhost TCP port nobody listens on right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def isolated_env(state_dir: Path, extra: dict | None = None) -> dict:
    """os.environ with HOME, XDG and Jupyter's dirs inside ``state_dir``."""
    env = dict(os.environ)
    dirs = {"HOME": "home", "XDG_CONFIG_HOME": "home/.config", "XDG_CACHE_HOME": "home/.cache",
            "XDG_DATA_HOME": "home/.local/share", "JUPYTER_CONFIG_DIR": "jupyter/config",
            "JUPYTER_DATA_DIR": "jupyter/data", "JUPYTER_RUNTIME_DIR": "jupyter/runtime",
            "IPYTHONDIR": "ipython", "MPLCONFIGDIR": "matplotlib"}
    for name, sub in dirs.items():
        path = state_dir / sub
        path.mkdir(parents=True, exist_ok=True)
        env[name] = str(path)
    env.pop("JUPYTER_PATH", None)
    env["JUPYTER_PLATFORM_DIRS"] = "1"
    env["PYTHONUNBUFFERED"] = "1"
    env.update(extra or {})
    return env


class JupyterServer:
    """A running ``jupyter lab`` or ``voila`` process; make one with
    ``JupyterServer.lab(root_dir, state_dir, env)`` or
    ``JupyterServer.voila_app(notebook, state_dir, env)``.

    ``state_dir`` gets its private HOME, settings, runtime dir and the log
    (``server.log``); ``env`` adds variables for the server and its kernels.

    Attributes
    ----------
    base : str
        ``http://127.0.0.1:<port>/``.
    token : str
    log_path : Path
    """

    @classmethod
    def lab(cls, root_dir: Path, state_dir: Path, env=None) -> "JupyterServer":
        """JupyterLab on ``root_dir`` with the test settings (see the module docstring)."""
        state_dir = Path(state_dir)
        settings = state_dir / "lab-user-settings"
        for name, values in LAB_USER_SETTINGS.items():
            path = settings / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(values))
        server = cls.__new__(cls)
        port, token = free_port(), secrets.token_hex(16)
        command = [str(JUPYTER), "lab", "--no-browser", "--ServerApp.ip=127.0.0.1",
                   f"--ServerApp.port={port}", "--ServerApp.port_retries=0",
                   f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={root_dir}",
                   f"--LabServerApp.user_settings_dir={settings}",
                   f"--LabServerApp.workspaces_dir={state_dir / 'lab-workspaces'}",
                   "--LabApp.expose_app_in_browser=True"]
        if os.getuid() == 0:
            command.append("--allow-root")
        server._start(command, root_dir, state_dir, env, port, token, voila=False)
        return server

    @classmethod
    def voila_app(cls, notebook: Path, state_dir: Path, env=None, options=None) -> "JupyterServer":
        """Voila serving one notebook (its directory is the root).

        ``options``: Voila's command-line options (default: only the
        extension denylist); e.g. ``autograder.lab.lecture.serve.VOILA_OPTIONS``,
        those of ``make demo`` (a preheated kernel: see ``wait_for_log``).
        """
        notebook = Path(notebook)
        server = cls.__new__(cls)
        port, token = free_port(), secrets.token_hex(16)
        if options is None:
            options = ["--VoilaConfiguration.extension_denylist=" + json.dumps(VOILA_DENYLIST)]
        command = [str(Path(sys.executable).parent / "voila"), str(notebook.name), "--no-browser",
                   f"--Voila.port={port}", "--Voila.ip=127.0.0.1", f"--Voila.token={token}",
                   *options]
        server._start(command, notebook.parent, state_dir, env, port, token, voila=True)
        return server

    def _start(self, command, root_dir, state_dir, env, port, token, voila):
        self.root_dir, self.state_dir = Path(root_dir), Path(state_dir)
        self.state_dir.mkdir(parents=True, exist_ok=True)
        self.port, self.token, self.voila = port, token, voila
        self.base = f"http://127.0.0.1:{port}/"
        self.log_path = self.state_dir / "server.log"
        self.env = isolated_env(self.state_dir, env)
        self._log = open(self.log_path, "w")
        self.process = subprocess.Popen(command, cwd=self.root_dir, env=self.env,
                                        stdout=self._log, stderr=subprocess.STDOUT,
                                        start_new_session=True)
        self._wait_until_up()

    def url(self, path: str = "", **query) -> str:
        """``base + path`` with the token (and ``query``) appended."""
        parts = [f"token={self.token}"] + [k if v is True else f"{k}={v}" for k, v in query.items()]
        return f"{self.base}{path}{'&' if '?' in path else '?'}{'&'.join(parts)}"

    def api(self, method: str, path: str):
        """A REST call (``api/...``) with the token; returns the decoded JSON or None."""
        request = urllib.request.Request(self.base + path, method=method,
                                         headers={"Authorization": f"token {self.token}"})
        with urllib.request.urlopen(request, timeout=30) as response:
            body = response.read()
        return json.loads(body) if body else None

    def _wait_until_up(self):
        deadline = time.monotonic() + START_TIMEOUT
        # Voila: a static file, not the page (each page request takes a kernel).
        probe = "voila/static/extension.js" if self.voila else "api/status"
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(f"server exited with {self.process.returncode}; "
                                   f"log:\n{self.log_path.read_text()[-3000:]}")
            try:
                request = urllib.request.Request(self.url(probe))
                with urllib.request.urlopen(request, timeout=5):
                    return
            except urllib.error.HTTPError:     # an answer, if not a 200: the server is up
                return
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                time.sleep(0.3)
        self.stop()
        raise RuntimeError(f"server did not answer within {START_TIMEOUT:.0f} s; "
                           f"log:\n{self.log_path.read_text()[-3000:]}")

    def wait_for_log(self, text: str, timeout: float = 300.0):
        """Block until ``text`` appears in the server's log (e.g. Voila's "is filled with"
        once its kernel pool is heated); RuntimeError after ``timeout`` seconds."""
        deadline = time.monotonic() + timeout
        while text not in self.log_path.read_text(errors="replace"):
            if self.process.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"{text!r} not in the server log after {timeout:.0f} s:\n"
                                   f"{self.log_path.read_text(errors='replace')[-3000:]}")
            time.sleep(0.2)

    def shutdown_kernels(self):
        """Shut every kernel of a Lab server down (``DELETE /api/kernels/<id>``)."""
        if self.voila or self.process.poll() is not None:
            return
        for kernel in self.api("GET", "api/kernels") or []:
            try:
                self.api("DELETE", f"api/kernels/{kernel['id']}")
            except urllib.error.URLError:
                pass

    def stop(self):
        """Kernels first, then the server's own process group (it started them)."""
        try:
            self.shutdown_kernels()
        except (urllib.error.URLError, OSError):
            pass
        if self.process.poll() is None:
            os.killpg(self.process.pid, 15)
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, 9)
                self.process.wait(timeout=10)
        self._log.close()
