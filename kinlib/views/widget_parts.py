"""Two small behaviours several widgets share."""
from __future__ import annotations

from contextlib import contextmanager

from .colours import message_html


class QuietChanges:
    """``with self._silently():`` changes widgets without running the callbacks
    for each change (the callbacks check ``self._quiet``)."""

    _quiet = False

    @contextmanager
    def _silently(self):
        quiet, self._quiet = self._quiet, True
        try:
            yield
        finally:
            self._quiet = quiet


class MessageLabel:
    """A ``message`` shown in ``self.label`` (an ipywidgets.HTML): '' when all is well."""

    _message = ""

    @property
    def message(self) -> str:
        """Why something is not shown as asked ('' when all is well)."""
        return self._message

    @message.setter
    def message(self, text: str):
        self._message = str(text)
        self.label.value = message_html(self._message)
