"""The one message every tab posts for the operator's log: a line for the Log tab and,
with ``title``, the app's subtitle (the procedure's state, say). A tab that only has
something to say posts this; the app writes it, so the log's format lives in one place."""

from __future__ import annotations

import textwrap

from textual.message import Message

TITLE_WIDTH = 72  # what the header holds beside "Vantage" on an 80-column terminal


class Note(Message):
    def __init__(self, text: str, title: str | None = None) -> None:
        """``title`` is shortened at a word, with an ellipsis, to fit the header; the log
        keeps the whole ``text``."""
        super().__init__()
        self.text = text
        self.title = None if title is None else textwrap.shorten(title, TITLE_WIDTH, placeholder=" …")
