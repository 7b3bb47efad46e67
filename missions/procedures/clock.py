"""The procedure's clock, injectable: every wait and timeout reads ``monotonic`` and sleeps
through ``sleep``, so a test can run a 600 s timeout in milliseconds with a clock whose
sleep advances time (as Textual's own tests inject theirs)."""

from __future__ import annotations

import time
from typing import Protocol


class Clock(Protocol):
    def monotonic(self) -> float: ...

    def sleep(self, seconds: float) -> None: ...


class SystemClock:
    """The wall's monotonic clock; the default."""

    monotonic = staticmethod(time.monotonic)
    sleep = staticmethod(time.sleep)


SYSTEM_CLOCK = SystemClock()
