"""Stage timings: every pipeline reports how long each of its stages took."""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager


class StageTimer:
    """Accumulates wall-clock seconds per named stage, in the order the stages first ran.

    >>> timer = StageTimer()
    >>> with timer.stage("load"):
    ...     pass
    >>> list(timer.as_dict())
    ['load', 'total']
    """

    def __init__(self) -> None:
        self._seconds: dict[str, float] = {}
        self._beside: dict[str, float] = {}

    def concurrent(self, name: str, seconds: float) -> None:
        """A stage that ran on another thread beside the others: reported, not in ``total``."""
        self._beside[name] = self._beside.get(name, 0.0) + seconds

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        start = time.perf_counter()
        try:
            yield
        finally:
            self._seconds[name] = self._seconds.get(name, 0.0) + time.perf_counter() - start

    def as_dict(self) -> dict[str, float]:
        """Seconds per stage plus ``total`` (the sum of the stages run in turn: the wall
        time), then the concurrent ones."""
        out = dict(self._seconds)
        out["total"] = sum(self._seconds.values())
        return out | self._beside
