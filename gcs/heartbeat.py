"""The GCS heartbeat: a thread of its own that nothing the rest of the GCS does can stop.

A vehicle with a GCS failsafe (ArduPilot's ``FS_GCS_ENABLE``, PX4's ``NAV_DLL_ACT``) takes
over when the ground station's heartbeats stop; MAVSDK drops a silent GCS. So the loop
keeps a fixed rate (each beat is due one period after the last was due, not after the
last send returned), survives any exception a send raises, says so once per kind of
fault, and keeps the health an operator's screen shows: when the last beat went out, the
longest gap so far, how many sends failed and why.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

STALL_PERIODS = 2.0  # a gap of more than two periods is a fault the operator must see


@dataclass(frozen=True)
class HeartbeatHealth:
    """How the GCS heartbeat is doing, at one moment."""

    period_s: float
    sent: int
    failures: int
    last_error: str  # '' while every send has worked
    since_last_s: float | None  # seconds since the last beat went out (None: none yet)
    max_gap_s: float  # the longest time between two beats that went out
    paused: bool

    @property
    def stalled(self) -> bool:
        """No beat for more than two periods (and not paused on purpose)."""
        if self.paused:
            return False
        if self.since_last_s is None:
            return self.failures > 0
        return self.since_last_s > self.period_s * STALL_PERIODS

    def describe(self) -> str:
        if self.paused:
            return "GCS heartbeat paused"
        if self.stalled:
            age = "never sent" if self.since_last_s is None else f"last sent {self.since_last_s:.1f} s ago"
            why = f": {self.last_error}" if self.last_error else ""
            return f"GCS heartbeat NOT SENT ({age}, {self.failures} failed sends{why})"
        return f"GCS heartbeat {1.0 / self.period_s:g} Hz, longest gap {self.max_gap_s:.2f} s"


def warn_on_stderr(text: str) -> None:
    print(f"vantage: warning: {text}", file=sys.stderr, flush=True)


class HeartbeatLoop:
    """Calls ``send_beat()`` every ``period_s`` from its own thread until ``close``."""

    def __init__(
        self,
        send_beat: Callable[[], None],
        period_s: float,
        name: str = "gcs-heartbeat",
        on_fault: Callable[[str], None] = warn_on_stderr,
    ) -> None:
        self._send_beat = send_beat
        self.period_s = period_s
        self._on_fault = on_fault
        self._stop = threading.Event()
        self._paused = threading.Event()
        self._lock = threading.Lock()
        self._sent = 0
        self._failures = 0
        self._last_error = ""
        self._last_sent: float | None = None
        self._max_gap_s = 0.0
        self._reported: set[str] = set()  # kinds of fault already said
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def pause(self, paused: bool = True) -> None:
        """Stop (or resume) the beats: how a test plays a GCS that went away."""
        if paused:
            self._paused.set()
        else:
            self._paused.clear()
            with self._lock:
                self._last_sent = None  # the pause is not a gap

    def health(self) -> HeartbeatHealth:
        with self._lock:
            since = None if self._last_sent is None else time.monotonic() - self._last_sent
            return HeartbeatHealth(
                self.period_s,
                self._sent,
                self._failures,
                self._last_error,
                since,
                self._max_gap_s,
                self._paused.is_set(),
            )

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)

    def _run(self) -> None:
        due = time.monotonic()
        while not self._stop.is_set():
            if not self._paused.is_set():
                self._beat()
            due += self.period_s
            now = time.monotonic()
            if due < now - self.period_s:  # fell far behind (a suspended process): no burst
                due = now
            self._stop.wait(max(due - now, 0.0))

    def _beat(self) -> None:
        try:
            self._send_beat()
        except Exception as exc:  # any fault: the loop must outlive it
            self._fault(exc)
            return
        now = time.monotonic()
        with self._lock:
            if self._last_sent is not None:
                self._max_gap_s = max(self._max_gap_s, now - self._last_sent)
            self._last_sent = now
            self._sent += 1
            recovered = bool(self._last_error)
            failures, self._last_error = self._failures, ""
        if recovered:
            self._reported.clear()
            self._on_fault(f"GCS heartbeat sending again (after {failures} failed sends in all)")

    def _fault(self, exc: Exception) -> None:
        text = f"{type(exc).__name__}: {exc}"
        with self._lock:
            self._failures += 1
            self._last_error = text
        kind = type(exc).__name__
        if kind not in self._reported:
            self._reported.add(kind)
            self._on_fault(f"GCS heartbeat could not be sent ({text}); retrying every {self.period_s:g} s")
