"""A lecture page's kernel goes when its page goes (``make demo``, Voila 0.5.13).

Voila gives every page load its own kernel (the preheated one, and heats the
next). Without this, the kernel of a page that was reloaded or closed stayed
alive until the culler came (``cull_idle_timeout``): 9 kernels of 110-220 MB
after 6 reloads. Voila's own remedy does not work here: its page sends
``POST voila/api/shutdown/<kernel id>`` on ``beforeunload``, but without the
``_xsrf`` cookie, which Voila's page never sets, so the server refuses it
("403 ... '_xsrf' argument missing from POST" in the log).

So the server does it: ``PageKernelConnection`` is the websocket connection
class of Voila's kernels (``--Voila.kernel_websocket_connection_class``,
see ``serve.VOILA_OPTIONS``). When a page's websocket closes (reload, tab
closed, browser gone) and, ``GRACE_S`` seconds later, nobody has connected
to that kernel again (a reconnect after a network hiccup would have), the
kernel is shut down through Voila's kernel manager (which also keeps its
pool of heated kernels right). Kernels in the pool were never connected to,
so they are never touched; kernels nobody ever connected to (a page closed
while still loading) are left to the culler.

Runs inside the Voila server process, not in a kernel: it imports
jupyter_server only (and lives outside ``autograder.lab.lecture``, whose
package imports the whole page: 1.6 s and ipywidgets in the server).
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
