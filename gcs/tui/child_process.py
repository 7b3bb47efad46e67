"""Planning that runs in a child process, so the TUI's own process keeps its GIL free.

The GCS heartbeat, the link's reader and the UI are threads of one Python process, and a
library that holds the GIL inside one long C call stalls them all: OR-Tools' routing
solver held it for its whole 2 s time limit in a coverage plan's sequencing, and
ArduCopter SITL saw no GCS heartbeat for 2.2 s (``tests/gcs/sitl/test_sitl_tui.py``).
A thread cannot fix that; a process can. The child is spawned (never forked from a
process with live link threads), gets its arguments pickled, and sends its progress and
its result (or its exception) back over a queue; the caller's ``stop_when()`` or exit ends it.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import queue
import sys
from collections.abc import Callable

from planning.errors import VantageError

POLL_S = 0.1


class ChildDied(VantageError):
    """The child process ended without a result (killed, or out of memory)."""


@contextlib.contextmanager
def _stderr_with_a_descriptor():
    """multiprocessing's resource tracker passes ``sys.stderr.fileno()`` to the process it
    starts; under Textual ``sys.stderr`` is a capture whose descriptor is -1 ("bad
    value(s) in fds_to_keep"), so the real one stands in while a child is started."""
    try:
        usable = sys.stderr.fileno() >= 0
    except (AttributeError, OSError, ValueError):
        usable = False
    if usable:
        yield
        return
    saved, sys.stderr = sys.stderr, sys.__stderr__
    try:
        yield
    finally:
        sys.stderr = saved


def _child(q, fn: Callable, args: tuple) -> None:
    # the parent's terminal is the TUI's screen: nothing the child prints may land on it
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)

    def progress(*a) -> None:
        q.put(("progress", a))

    try:
        q.put(("result", fn(*args, progress=progress)))
    except BaseException as exc:  # every failure goes back to the parent
        try:
            q.put(("error", exc))
        except Exception:  # an exception that does not pickle: its text
            q.put(("error", RuntimeError(f"{type(exc).__name__}: {exc}")))


class ChildRun:
    """``fn(*args, progress=...)`` in a spawned process; ``result()`` waits for it."""

    def __init__(self, fn: Callable, args: tuple, progress: Callable | None = None) -> None:
        ctx = multiprocessing.get_context("spawn")
        self._progress = progress
        with _stderr_with_a_descriptor():  # the queue's lock starts the resource tracker
            self._q = ctx.Queue()
            self._proc = ctx.Process(
                target=_child, args=(self._q, fn, args), daemon=True, name="vantage-plan"
            )
            self._proc.start()

    def result(self, stop_when: Callable[[], bool] = lambda: False):
        """The child's return value; its exception is raised here, as is ``ChildDied``
        (also when ``stop_when()`` holds: the child is ended)."""
        try:
            while True:
                try:
                    kind, payload = self._q.get(timeout=POLL_S)
                except queue.Empty:
                    if stop_when():
                        raise ChildDied("cancelled") from None
                    if not self._proc.is_alive():
                        raise ChildDied(
                            f"the planning process ended (exit code {self._proc.exitcode})"
                        ) from None
                    continue
                if kind == "progress":
                    if self._progress is not None:
                        self._progress(*payload)
                elif kind == "result":
                    return payload
                else:
                    raise payload
        finally:
            self.stop()

    def stop(self) -> None:
        if self._proc.is_alive():
            self._proc.terminate()
        self._proc.join(timeout=5)
        self._q.close()


def run_in_child(fn: Callable, args: tuple, progress: Callable | None = None, stop_when=lambda: False):
    """``fn(*args, progress=progress)`` in a child process, its result here."""
    return ChildRun(fn, args, progress).result(stop_when)
