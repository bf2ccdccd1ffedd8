"""Fixtures of the browser tests: Chromium, one JupyterLab server, one Voila, one browser.

Everything here is session-scoped, so the whole run starts each server and
the browser once and opens the notebooks in sequence.

- ``chromium``: path of Debian's Chromium (``$KINLIB_CHROMIUM`` or
  /usr/bin/chromium); the tests skip without it, and fail when CI=true.
- ``workspace``: a temp copy of notebooks/ (runs never write into the repo)
  and an answers folder for ``@student`` (``$KINLIB_ANSWERS`` of the server),
  seeded with the reference, so each notebook also works on its own; the
  notebooks overwrite it with their own answers as they run.
- ``lab_server``: JupyterLab on a free localhost port (see lab_server.py).
- ``voila_server``: Voila on notebooks/demo/lecture.ipynb (the lecturer's page).
- ``browser``: a Playwright persistent context on Chromium, with its own
  fresh user-data dir and HOME (software WebGL via SwiftShader).
- each test module opens its own pages from ``browser`` (one per notebook,
  module-scoped), with a console_log.ConsoleLog attached as ``page.console``.
- ``screenshot(page_or_locator, name)``: saves build/screenshots/<test>-<name>.png,
  prints the path, returns the pixels.
"""
from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import pytest

from conftest import REPO, require

from .lab_server import JupyterServer, isolated_env
from .console_log import ConsoleLog
from .pixels import decode_png

CHROMIUM = Path(os.environ.get("KINLIB_CHROMIUM", "/usr/bin/chromium"))
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update",
                  "--disable-sync", "--enable-unsafe-swiftshader"]
"""What worked here (../shared/NOTES-jupyter.md): WebGL 1 and 2 in software."""
VIEWPORT = {"width": 1280, "height": 1000}
SCREENSHOTS = REPO / "build" / "screenshots"


def launch_chromium(playwright, chromium: Path, profile: Path, home: Path, viewport: dict):
    """Headless Chromium with CHROMIUM_FLAGS, its profile in ``profile`` and its HOME (and
    XDG folders) in ``home``: a playwright persistent context (the tests' and the benchmark's)."""
    return playwright.chromium.launch_persistent_context(
        str(profile), executable_path=str(chromium), headless=True,
        args=CHROMIUM_FLAGS, env=isolated_env(home), viewport=viewport, device_scale_factor=1)


def pytest_collection_modifyitems(items):
    for item in items:
        if Path(str(item.fspath)).parent == Path(__file__).parent:
            item.add_marker(pytest.mark.browser)


@pytest.fixture(scope="session")
def chromium() -> Path:
    require(CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK),
            f"Chromium not found at {CHROMIUM} (apt-get install chromium, or set KINLIB_CHROMIUM)")
    return CHROMIUM


@pytest.fixture(scope="session")
def workspace(tmp_path_factory, chromium) -> Path:
    """A temp folder with ``notebooks/`` (a copy) and ``answers/`` (seeded with the reference)."""
    from autograder.grader.reference_source import solution_source
    from kinlib.assignment import FUNCTION_NAMES

    root = tmp_path_factory.mktemp("browser-workspace")
    shutil.copytree(REPO / "notebooks", root / "notebooks",
                    ignore=shutil.ignore_patterns("my-answers", ".ipynb_checkpoints"))
    answers = root / "answers"
    answers.mkdir()
    for name in FUNCTION_NAMES:
        (answers / f"{name}.py").write_text(solution_source(name), encoding="utf-8")
    return root


@pytest.fixture(scope="session")
def lab_server(workspace):
    server = JupyterServer.lab(workspace / "notebooks", workspace / "lab-state",
                               env={"KINLIB_ANSWERS": str(workspace / "answers")})
    yield server
    server.stop()


@pytest.fixture(scope="session")
def voila_server(workspace):
    """Voila on the lecture page (a temp copy of notebooks/demo/lecture.ipynb), with the
    options of ``make demo`` (a preheated kernel, culling)."""
    from autograder.lab.lecture.serve import VOILA_OPTIONS

    lecture = workspace / "notebooks" / "demo" / "lecture.ipynb"
    require(lecture.is_file(), f"no lecture page at {lecture}")
    server = JupyterServer.voila_app(lecture, workspace / "voila-state",
                                     env={"KINLIB_ANSWERS": str(workspace / "answers"),
                                          "KINLIB_CACHE": str(workspace / "kinlib-cache")},
                                     options=VOILA_OPTIONS)
    yield server
    server.stop()


@pytest.fixture(scope="session")
def browser(chromium, workspace):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        context = launch_chromium(playwright, chromium, workspace / "chromium-profile",
                                  workspace / "chromium-home", VIEWPORT)
        context.set_default_timeout(60_000)
        yield context
        context.close()


@pytest.fixture
def screenshot(request):
    """``screenshot(page_or_locator, name)``: save build/screenshots/<test>-<name>.png, return pixels."""
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    test = re.sub(r"[^A-Za-z0-9_.-]+", "-", request.node.name).strip("-")

    def take(target, name: str):
        path = SCREENSHOTS / f"{test}-{name}.png"
        png = target.screenshot(path=str(path))
        print(f"screenshot: {path}")
        return decode_png(png)

    return take
