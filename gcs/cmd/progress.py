"""Progress for long operations: a bar on a terminal, a plain line per tenth otherwise."""

from __future__ import annotations

import sys


class ProgressPrinter:
    def __init__(self, stream=None, enabled: bool = True) -> None:
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._last: dict[str, int] = {}

    def __call__(self, phase: str, done: int, total: int) -> None:
        if not self.enabled or total <= 0:
            return
        if self.tty:
            width = 30
            filled = int(width * done / total)
            self.stream.write(f"\r{phase:<8} [{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
            if done >= total:
                self.stream.write("\n")
            self.stream.flush()
            return
        tenth = 10 * done // total
        if self._last.get(phase, -1) < tenth:
            self._last[phase] = tenth
            self.stream.write(f"{phase}: {done}/{total}\n")
