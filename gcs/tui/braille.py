"""Drawing in braille: each terminal cell holds 2 x 4 dots, so a map has 8 dots a cell.

``BrailleCanvas`` is a dot raster (4 rows x 2 columns of dots per cell) with a colour
class per cell; lines and polygons are drawn with OpenCV (``cv2.polylines``), the field's
tool for rasterizing, on the whole frame at once rather than cell by cell in Python.
``cells()`` turns the dots into characters with numpy.
"""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np
from rich.segment import Segment
from rich.style import Style
from textual.strip import Strip

# bit of each dot in a braille cell, by (row, column) inside the cell (Unicode's numbering)
DOT_BITS = np.array([[0x01, 0x08], [0x02, 0x10], [0x04, 0x20], [0x40, 0x80]], np.uint16)
# the 256 braille characters by dot pattern; the empty one drawn as a space
BRAILLE = np.array([" ", *(chr(0x2800 + i) for i in range(1, 256))], dtype=object)


class BrailleCanvas:
    def __init__(self, cols: int, rows: int) -> None:
        self.cols, self.rows = max(cols, 1), max(rows, 1)
        self.dots = np.zeros((self.rows * 4, self.cols * 2), np.uint8)
        self.colour = np.zeros((self.rows, self.cols), np.uint8)  # 0: none

    def polylines(self, rings_px: list[np.ndarray], colour: int, closed: bool = True) -> None:
        """Draw rings (in dot coordinates, x right, y down) in colour class ``colour``."""
        if not rings_px:
            return
        pts = [np.round(r).astype(np.int32).reshape(-1, 1, 2) for r in rings_px]
        layer = np.zeros_like(self.dots)
        cv2.polylines(layer, pts, closed, 1, 1, lineType=cv2.LINE_8)
        self.dots |= layer
        hit = layer.reshape(self.rows, 4, self.cols, 2).any(axis=(1, 3))
        self.colour[hit] = np.maximum(self.colour[hit], colour)

    def points(self, xy_px: np.ndarray, colour: int) -> None:
        if not len(xy_px):
            return
        ij = np.round(np.asarray(xy_px)).astype(int)
        ok = (ij[:, 0] >= 0) & (ij[:, 0] < self.cols * 2) & (ij[:, 1] >= 0) & (ij[:, 1] < self.rows * 4)
        ij = ij[ok]
        self.dots[ij[:, 1], ij[:, 0]] = 1
        r, c = ij[:, 1] // 4, ij[:, 0] // 2
        self.colour[r, c] = np.maximum(self.colour[r, c], colour)

    def cells(self) -> np.ndarray:
        """(rows, cols) array of one-character strings."""
        d = self.dots.reshape(self.rows, 4, self.cols, 2).astype(np.uint16)
        return BRAILLE[(d * DOT_BITS[None, :, None, :]).sum(axis=(1, 3))]


def to_strips(
    chars: np.ndarray,
    colours: np.ndarray,
    glyphs: dict[tuple[int, int], tuple[str, str]],
    colour_of: Callable[[int], str],
) -> list[Strip]:
    """One Textual strip per row; runs of one style become one segment, and ``glyphs``
    ((row, col) -> (character, colour)) are drawn over the braille."""
    out = []
    for row in range(chars.shape[0]):
        segments, run, run_style = [], [], None
        for col, ch in enumerate(chars[row]):
            g = glyphs.get((row, col))
            if g is not None:
                ch, colour = g
                style = Style(color=colour, bold=True)
            else:
                c = int(colours[row, col])
                style = Style(color=colour_of(c)) if c else None
            if style != run_style and run:
                segments.append(Segment("".join(run), run_style))
                run = []
            run_style = style
            run.append(ch)
        if run:
            segments.append(Segment("".join(run), run_style))
        out.append(Strip(segments))
    return out
