"""The landing check's one helper thread, so that its work uses the machine's second core.

The check runs on the caller's thread. The helper thread prepares the map's side of the
match meanwhile (``perception.map_outline``) and, when it is free, takes a share of a
batch of independent calls that spend their time in OpenCV, which releases the GIL:
``shared_map``, for the heading correlations (11.5 against 7.0 ms a real Delft patch,
timed around the call in the check). A thread, not a process: the inputs are shared,
not copied, and each batch is a few milliseconds. (The roofs' alpha shapes shared the
same way gained nothing measurable: their numpy steps hold the GIL, and the helper is
often still on the map's side then.)
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")

# started on first use: a check pays no start-up
_helper: ThreadPoolExecutor | None = None
_helper_thread: threading.Thread | None = None


def helper() -> ThreadPoolExecutor:
    """The one helper thread (an executor of one worker)."""
    global _helper
    if _helper is None:
        _helper = ThreadPoolExecutor(1, thread_name_prefix="check-helper", initializer=_note_thread)
    return _helper


def _note_thread() -> None:
    global _helper_thread
    _helper_thread = threading.current_thread()


def shared_map(fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
    """``[fn(x) for x in items]``, the same results in the same order, with the helper
    thread taking items from the same queue as the caller while it is free. If it is busy
    (the map's side still running), the caller does them all and loses nothing: the
    helper's share is cancelled before it starts. An exception of ``fn`` is raised here,
    after the helper has stopped taking items."""
    n = len(items)
    if n < 2 or threading.current_thread() is _helper_thread:
        return [fn(x) for x in items]
    results: list = [None] * n
    lock = threading.Lock()
    state = {"next": 0}

    def take() -> int:
        with lock:
            i = state["next"]
            state["next"] = min(i + 1, n)
            return i

    def drain() -> None:
        while (i := take()) < n:
            try:
                results[i] = fn(items[i])
            except BaseException:
                with lock:
                    state["next"] = n  # the other side stops at its next item
                raise

    share = helper().submit(drain)
    try:
        drain()
    finally:
        if not share.cancel():
            share.result()  # waits for the item it holds; raises its exception
    return results
