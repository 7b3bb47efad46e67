"""The one message every tab posts for the operator's log: a line for the Log tab and,
with ``title``, the app's subtitle (the procedure's state, say). A tab that only has
something to say posts this; the app writes it, so the log's format lives in one place."""

from __future__ import annotations

from textual.message import Message


class Note(Message):
    def __init__(self, text: str, title: str | None = None) -> None:
        super().__init__()
        self.text, self.title = text, title
