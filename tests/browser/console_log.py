"""ConsoleLog: the browser console's errors during a test, minus a documented whitelist.

Only ``console.error`` messages and uncaught page errors count (Lab logs
much at debug/warning level). Each whitelist entry is a substring and the
reason it is harmless.
"""
from __future__ import annotations

WHITELIST = {
    # pythreejs's DirectionalLight/PointLight set their state before their
    # shadow object exists; the light works (../shared/NOTES-jupyter.md).
    "Error setting state: t.on is not a function": "pythreejs lights, harmless",
    # Voila's page loads Font Awesome from a CDN; offline only icons are missing.
    "font-awesome": "icons from a CDN, offline",
    "fontawesome": "icons from a CDN, offline",
}


class ConsoleLog:
    """Collects a page's console errors from the moment it is attached.

    ``errors()`` returns those not matched by ``WHITELIST``, as text.
    """

    def __init__(self, page):
        self.page = page
        self.messages = []
        page.on("console", self._on_console)
        page.on("pageerror", self._on_page_error)
        page.on("requestfailed", self._on_request_failed)

    def _on_console(self, message):
        if message.type == "error":
            location = message.location or {}
            self.messages.append(f"console.error: {message.text} ({location.get('url', '')})")

    def _on_page_error(self, error):
        self.messages.append(f"page error: {error}")

    def _on_request_failed(self, request):
        self.messages.append(f"request failed: {request.url} {request.failure}")

    def clear(self):
        self.messages.clear()

    def errors(self) -> list[str]:
        """The collected errors that no whitelist entry explains."""
        return [m for m in self.messages
                if not any(allowed.lower() in m.lower() for allowed in WHITELIST)]

    def detach(self):
        self.page.remove_listener("console", self._on_console)
        self.page.remove_listener("pageerror", self._on_page_error)
        self.page.remove_listener("requestfailed", self._on_request_failed)
