"""How ``make demo`` and ``make demo-lab`` serve the lecture, without a browser
(tests/browser/test_lecture_kernels.py and test_demo_lab.py drive them for real).
"""
from __future__ import annotations

import asyncio
import json
import logging
from concurrent.futures import ThreadPoolExecutor

from autograder.lab import voila_kernels
from autograder.lab.lecture import serve


def option(name: str) -> str:
    """The value of ``--name=value`` in ``serve.VOILA_OPTIONS``."""
    values = [o.split("=", 1)[1] for o in serve.VOILA_OPTIONS if o.startswith(f"--{name}=")]
    assert len(values) == 1, f"{name}: {values}"
    return values[0]


def test_voila_shuts_a_page_kernel_down_with_the_connection_class_it_can_import():
    from jupyter_server.services.kernels.connection.channels import ZMQChannelsWebsocketConnection
    from traitlets.utils.importstring import import_item

    named = import_item(option("Voila.kernel_websocket_connection_class"))
    assert named is voila_kernels.PageKernelConnection
    assert issubclass(named, ZMQChannelsWebsocketConnection)


def test_voila_never_culls_a_connected_page_and_culls_an_orphan_within_minutes():
    assert option("MappingKernelManager.cull_connected") == "False"
    idle, interval = int(option("MappingKernelManager.cull_idle_timeout")), int(
        option("MappingKernelManager.cull_interval"))
    assert 60 <= idle and idle + interval <= 300, "orphans go within 5 minutes, not 10"


class FakeManager:
    """What shut_down_if_nobody_connected uses of Voila's kernel manager."""

    def __init__(self, connections: dict):
        self._kernel_connections = dict(connections)
        self.shut_down = []

    def __contains__(self, kernel_id):
        return kernel_id in self._kernel_connections

    async def shutdown_kernel(self, kernel_id):
        self.shut_down.append(kernel_id)
        del self._kernel_connections[kernel_id]


def test_a_kernel_nobody_reconnected_to_is_shut_down_and_others_are_left():
    manager = FakeManager({"gone": 0, "reconnected": 1})
    log = logging.getLogger("test")
    # In a thread of its own: a test run earlier in this process may have left an event
    # loop running in the main thread (seen in CI: "asyncio.run() cannot be called from a
    # running event loop").
    with ThreadPoolExecutor(max_workers=1) as thread:
        results = [thread.submit(asyncio.run, voila_kernels.shut_down_if_nobody_connected(manager, kid, log))
                   .result() for kid in ("gone", "reconnected", "never-started")]
    assert results == [True, False, False]
    assert manager.shut_down == ["gone"] and "reconnected" in manager


def test_the_lab_hides_the_news_popup_and_nbgrader(tmp_path):
    folder = serve.lab_config_dir(tmp_path)
    page = json.loads((folder / "labconfig" / "page_config.json").read_text())
    assert page["disabledExtensions"]["@jupyter/nbgrader"] is True
    overrides = json.loads((folder / "labconfig" / "overrides.json").read_text())
    notification = overrides["@jupyterlab/apputils-extension:notification"]
    assert notification["fetchNews"] == "false" and notification["checkForUpdates"] is False
