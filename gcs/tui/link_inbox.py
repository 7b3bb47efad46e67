"""What the links say for the operator, collected from any thread until the app shows it.

A ``Link`` says what the operator must know through a ``notify`` callable, from its own
threads, and may be opened before the app runs (``vantage tui --connect``). Printing to
stderr under a full-screen UI would tear the screen, so the TUI hands its links this
inbox instead, and the app drains it into the log and a toast twice a second.
"""

from __future__ import annotations

import collections
import threading


class LinkInbox:
    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._notes: collections.deque[str] = collections.deque(maxlen=200)

    def __call__(self, text: str) -> None:
        with self._lock:
            self._notes.append(text)

    def drain(self) -> list[str]:
        with self._lock:
            notes = list(self._notes)
            self._notes.clear()
        return notes
