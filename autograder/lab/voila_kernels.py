"""A lecture page's kernel goes when its page goes (``make demo``, Voila 0.5.13).

``PageKernelConnection`` is the websocket connection class of Voila's
kernels (``--Voila.kernel_websocket_connection_class``, see
``serve.VOILA_OPTIONS``): when a page's websocket closes and nobody has
connected to that kernel again ``GRACE_S`` seconds later, the kernel is shut
down through Voila's kernel manager. Kernels in the pool, and kernels nobody
ever connected to, are left to the culler.

Runs inside the Voila server process, not in a kernel: it imports
jupyter_server only (and lives outside ``autograder.lab.lecture``, whose
package imports the whole page: 1.6 s and ipywidgets in the server).

Design notes: docs/internals.md, section autograder/lab/voila_kernels.py.
"""
from __future__ import annotations

import asyncio

from jupyter_server.services.kernels.connection.channels import ZMQChannelsWebsocketConnection

GRACE_S = 5.0
"""Seconds a kernel without connections is kept for the same page to reconnect."""


async def shut_down_if_nobody_connected(manager, kernel_id: str, log) -> bool:
    """Shut ``kernel_id`` down if it still runs and has no websocket connections; True if it did."""
    if kernel_id not in manager or manager._kernel_connections.get(kernel_id, 0) > 0:
        return False
    log.info("Page of kernel %s gone for %.0f s: shutting its kernel down", kernel_id, GRACE_S)
    try:
        await manager.shutdown_kernel(kernel_id)
    except (KeyError, RuntimeError):          # already shut down or never started
        return False
    return True


class PageKernelConnection(ZMQChannelsWebsocketConnection):
    """Jupyter's kernel websocket connection; on the last disconnect the kernel is shut
    down after ``GRACE_S`` unless someone connects to it again (module docstring)."""

    def disconnect(self):
        result = super().disconnect()
        manager, kernel_id, log = self.multi_kernel_manager, self.kernel_id, self.log
        if manager._kernel_connections.get(kernel_id, 0) == 0:
            loop = asyncio.get_event_loop()
            loop.call_later(GRACE_S, lambda: asyncio.ensure_future(
                shut_down_if_nobody_connected(manager, kernel_id, log)))
        return result
