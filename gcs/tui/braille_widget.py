"""A widget that draws its whole frame at once and serves it line by line (Textual's
line API): the frame is redrawn only when the size changes or ``redraw()`` is called,
and ``frame_ms`` says how long the last one took."""

from __future__ import annotations

import time

from textual.strip import Strip
from textual.widget import Widget


class FrameWidget(Widget):
    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self._strips: list[Strip] = []
        self._drawn_size = (0, 0)
        self.frame_ms = 0.0
        self.frames = 0

    def redraw(self) -> None:
        self._drawn_size = (0, 0)
        self.refresh()

    def render_line(self, y: int) -> Strip:
        size = (self.size.width, self.size.height)
        if size != self._drawn_size:
            started = time.perf_counter()
            self._drawn_size = size
            self._strips = self.draw(*size)
            self.frame_ms = (time.perf_counter() - started) * 1000
            self.frames += 1
        return self._strips[y] if y < len(self._strips) else Strip.blank(self.size.width)

    def draw(self, cols: int, rows: int) -> list[Strip]:
        """The frame's rows, for a widget of ``cols`` x ``rows`` cells."""
        raise NotImplementedError
