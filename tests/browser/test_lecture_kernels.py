"""The lecture page in Voila keeps one kernel per open page (``make demo``'s options).

Voila (preheated, ``autograder.lab.lecture.serve.VOILA_OPTIONS``) keeps one
kernel heated for the next visitor and gives each page the heated one. A
page that goes (reload, close) asks Voila to shut its kernel down
(``beforeunload`` -> ``POST voila/api/shutdown/<id>``, Voila's own); a kernel
that nobody is connected to is culled after ``serve.CULL_IDLE_S`` seconds
anyway (a browser that died without saying so).

Voila's server has no kernel list (``GET api/kernels`` is not routed), so the
test counts the kernel processes (ipykernel) of the server's process tree.
It opens the page, reloads it ``RELOADS`` times, then closes it, and waits
for the counts (polling, with generous ceilings), never for fixed times.

Its own Voila server (not the session's ``voila_server``): the counts must
not see the kernels of the other tests' pages.
"""
from __future__ import annotations

import importlib.util
import time

import pytest

from conftest import require

from .console_log import ConsoleLog

PAGE_TIMEOUT_MS = 180_000
RELOADS = 6
MOST_AFTER_RELOADS = 2
"""The open page's kernel and the heated one for the next visitor."""
CLOSED_GONE_S = 60.0
"""A closed page's kernel is gone within this (the brief's bound)."""
HEATED_CEILING_S = 300.0
"""How long the server may take to heat its first kernel on 2 busy cores."""


@pytest.fixture(scope="module")
def voila_alone(workspace, tmp_path_factory):
    from autograder.lab.lecture.serve import VOILA_OPTIONS

    from .lab_server import JupyterServer

    lecture = workspace / "notebooks" / "demo" / "lecture.ipynb"
    server = JupyterServer.voila_app(lecture, tmp_path_factory.mktemp("voila-kernels"),
                                     env={"KINLIB_ANSWERS": str(workspace / "answers"),
                                          "KINLIB_CACHE": str(workspace / "kinlib-cache")},
                                     options=VOILA_OPTIONS)
    yield server
    server.stop()


def kernels(server) -> list:
    """The ipykernel processes under the server."""
    import psutil

    found = []
    for process in psutil.Process(server.process.pid).children(recursive=True):
        try:
            if "ipykernel" in " ".join(process.cmdline()):
                found.append(process)
        except psutil.Error:
            pass
    return found


def wait_for_kernels(server, done, what: str, ceiling: float) -> int:
    """Poll the kernel count until ``done(count)``; fail with ``what`` after ``ceiling`` s."""
    deadline = time.monotonic() + ceiling
    while True:
        count = len(kernels(server))
        if done(count):
            return count
        if time.monotonic() > deadline:
            pytest.fail(f"{what}: {count} kernels after {ceiling:.0f} s; log:\n"
                        f"{server.log_path.read_text(errors='replace')[-3000:]}")
        time.sleep(0.25)


def open_lecture(page, server):
    page.goto(server.url(""), timeout=PAGE_TIMEOUT_MS)
    page.locator(".kin-tabs").wait_for(state="visible", timeout=PAGE_TIMEOUT_MS)


def page_kernel_id(page) -> str:
    return page.evaluate("() => JSON.parse(document.getElementById('jupyter-config-data')"
                         ".textContent).kernelId")


def test_reloads_leave_one_kernel_per_page_and_a_closed_page_none(browser, voila_alone):
    require(importlib.util.find_spec("psutil") is not None, "psutil is not installed")
    server = voila_alone
    server.wait_for_log("is filled with", timeout=HEATED_CEILING_S)
    wait_for_kernels(server, lambda n: n >= 1, "the heated kernel", HEATED_CEILING_S)
    page = browser.new_page()
    page.console = ConsoleLog(page)
    seen = set()
    try:
        open_lecture(page, server)
        seen.add(page_kernel_id(page))
        for reload in range(RELOADS):
            page.reload(timeout=PAGE_TIMEOUT_MS)
            page.locator(".kin-tabs").wait_for(state="visible", timeout=PAGE_TIMEOUT_MS)
            seen.add(page_kernel_id(page))
            count = wait_for_kernels(server, lambda n: n <= MOST_AFTER_RELOADS,
                                     f"after reload {reload + 1}", CLOSED_GONE_S)
            print(f"reload {reload + 1}: {count} kernels")
        assert len(seen) == RELOADS + 1, "each load got its own kernel"
        count = len(kernels(server))
        print(f"after {RELOADS} reloads: {count} kernels ({len(seen)} pages served)")
        assert count <= MOST_AFTER_RELOADS
    finally:
        page.console.detach()
        page.close()
    closed = time.monotonic()
    count = wait_for_kernels(server, lambda n: n <= 1, "after closing the page", CLOSED_GONE_S)
    print(f"page closed: {count} kernel(s) left (the heated one) after {time.monotonic() - closed:.1f} s")
    # Honest use still works: the heated kernel serves the next visitor.
    again = browser.new_page()
    try:
        open_lecture(again, server)
        assert page_kernel_id(again) not in seen
    finally:
        again.close()
