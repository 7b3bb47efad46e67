"""The map canvas: building footprints in braille, coloured by height, with overlays.

Keys: arrows pan, + and - zoom, mouse wheel zooms, a click moves the cursor (its local and
lat/lon coordinates are posted as ``CursorMoved``). The frame is drawn once per view
change (``frame_ms`` says how long it took) and served line by line (Textual's line API).
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from textual.binding import Binding, BindingType
from textual.message import Message
from textual.strip import Strip

from gcs.tui.braille import BrailleCanvas, to_strips
from gcs.tui.braille_widget import FrameWidget
from gcs.tui.map_layers import MapScene

HEIGHT_COLOURS = ("", "#6c7a89", "#4aa3df", "#2ecc71", "#f1c40f", "#e67e22", "#e74c3c")
OVERLAY_COLOUR = {
    "surface": "#7f8c8d",
    "views": "#9b59b6",
    "paths": "#1abc9c",
    "perches": "#f39c12",
    "edges": "#d35400",
    "hazards": "#e74c3c",
    "target": "#ff00ff",
    "vehicle": "#ffffff",
    "trail": "#95a5a6",
    "cursor": "#ffff00",
}
ARROWS = "↑↗→↘↓↙←↖"


class MapCanvas(FrameWidget, can_focus=True):
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("left", "pan(-1, 0)", "Pan", show=False),
        Binding("right", "pan(1, 0)", "Pan", show=False),
        Binding("up", "pan(0, 1)", "Pan", show=False),
        Binding("down", "pan(0, -1)", "Pan", show=False),
        Binding("plus,equals_sign", "zoom(0.7)", "Zoom in"),
        Binding("minus", "zoom(1.4)", "Zoom out"),
    ]

    class CursorMoved(Message):
        def __init__(self, x_m: float, y_m: float) -> None:
            super().__init__()
            self.x_m, self.y_m = x_m, y_m

    def __init__(self, scene: MapScene, **kwargs) -> None:
        super().__init__(**kwargs)
        self.scene = scene
        b = scene.city.bounds_m
        self.centre = np.array([(b[0] + b[2]) / 2, (b[1] + b[3]) / 2])
        self.m_per_dot = max((b[2] - b[0]) / 300.0, 0.5)
        self.shown = {"buildings", "hazards", "surface", "views", "paths", "perches", "vehicles"}
        self.cursor_m = self.centre.copy()

    # --- view ------------------------------------------------------------------------------
    def to_dots(self, xy_m: np.ndarray) -> np.ndarray:
        """Map metres -> dot coordinates (x right, y down) of the current view."""
        w, h = self.size.width * 2, self.size.height * 4
        xy = (np.asarray(xy_m, float)[..., :2] - self.centre) / self.m_per_dot
        return np.stack([xy[..., 0] + w / 2, h / 2 - xy[..., 1]], axis=-1)

    def to_map(self, col: int, row: int) -> np.ndarray:
        w, h = self.size.width * 2, self.size.height * 4
        dx, dy = (col * 2 + 1) - w / 2, h / 2 - (row * 4 + 2)
        return self.centre + np.array([dx, dy]) * self.m_per_dot

    def action_pan(self, dx: int, dy: int) -> None:
        span = self.m_per_dot * np.array([self.size.width * 2, self.size.height * 4]) / 4
        self.centre = self.centre + np.array([dx, dy]) * span
        self.redraw()

    def action_zoom(self, factor: float) -> None:
        self.m_per_dot = float(np.clip(self.m_per_dot * factor, 0.05, 200.0))
        self.redraw()

    def centre_on(self, xy_m, m_per_dot: float | None = None) -> None:
        self.centre = np.asarray(xy_m, float)[:2].copy()
        if m_per_dot is not None:
            self.m_per_dot = m_per_dot
        self.redraw()

    def toggle(self, layer: str) -> None:
        self.shown ^= {layer}
        self.redraw()

    def on_mouse_scroll_up(self, event) -> None:
        self.action_zoom(0.8)

    def on_mouse_scroll_down(self, event) -> None:
        self.action_zoom(1.25)

    def on_click(self, event) -> None:
        self.cursor_m = self.to_map(event.x, event.y)
        self.post_message(self.CursorMoved(*self.cursor_m))
        self.redraw()

    # --- drawing ---------------------------------------------------------------------------
    def draw(self, cols: int, rows: int) -> list[Strip]:
        canvas = BrailleCanvas(cols, rows)
        glyphs: dict[tuple[int, int], tuple[str, str]] = {}
        s = self.scene
        if "buildings" in self.shown and len(s.ring_sizes):
            self._buildings(canvas, cols, rows)
        if "surface" in self.shown and len(s.surface_m):
            canvas.points(self.to_dots(s.surface_m), 7)
        if "paths" in self.shown:
            for path in s.paths_m:
                canvas.polylines([self.to_dots(path)], 8, closed=True)
        if "views" in self.shown and len(s.view_dirs_m):
            canvas.polylines([self.to_dots(d) for d in s.view_dirs_m], 9, closed=False)
        if "perches" in self.shown and len(s.perch_edges_m):
            canvas.polylines([self.to_dots(e) for e in s.perch_edges_m], 10, closed=False)
        chars = canvas.cells()
        colours = canvas.colour
        if "views" in self.shown:
            for p in s.views_m:
                self._glyph(glyphs, p, "◦", "views")
        if "perches" in self.shown:
            for rank, p in enumerate(s.perches_m[:3], 1):
                self._glyph(glyphs, p, str(rank), "perches")
        if "hazards" in self.shown:
            for h in s.hazards_m:
                self._glyph(glyphs, h, "☢", "hazards")
        if s.target_m is not None:
            self._glyph(glyphs, s.target_m, "◎", "target")
        if "vehicles" in self.shown:
            for v in s.vehicles.values():
                for t in v.trail_m[-40:]:
                    self._glyph(glyphs, t, "·", "trail")
                self._glyph(glyphs, v.xy_m, ARROWS[int(((v.heading_deg % 360) + 22.5) // 45) % 8], "vehicle")
        self._glyph(glyphs, self.cursor_m, "+", "cursor")
        return to_strips(chars, colours, glyphs, _colour_of)

    def _buildings(self, canvas: BrailleCanvas, cols: int, rows: int) -> None:
        s = self.scene
        half = np.array([cols * 2, rows * 4]) * self.m_per_dot / 2
        lo, hi = self.centre - half, self.centre + half
        b = s.ring_bounds
        visible = (b[:, 2] >= lo[0]) & (b[:, 0] <= hi[0]) & (b[:, 3] >= lo[1]) & (b[:, 1] <= hi[1])
        dots = self.to_dots(s.ring_vertices)
        starts = np.concatenate([[0], np.cumsum(s.ring_sizes)[:-1]])
        for cls in np.unique(s.height_class[visible]):
            idx = np.flatnonzero(visible & (s.height_class == cls))
            rings = [dots[starts[i] : starts[i] + s.ring_sizes[i]] for i in idx]
            canvas.polylines(rings, int(cls))

    def _glyph(self, glyphs, xy_m, char: str, kind: str) -> None:
        d = self.to_dots(np.asarray(xy_m, float)[None, :2])[0]
        col, row = math.floor(d[0] / 2), math.floor(d[1] / 4)
        if 0 <= col < self.size.width and 0 <= row < self.size.height:
            glyphs[(row, col)] = (char, OVERLAY_COLOUR[kind])


def _colour_of(cls: int) -> str:
    if cls < len(HEIGHT_COLOURS):
        return HEIGHT_COLOURS[cls]
    return {
        7: OVERLAY_COLOUR["surface"],
        8: OVERLAY_COLOUR["paths"],
        9: OVERLAY_COLOUR["views"],
        10: OVERLAY_COLOUR["edges"],
    }.get(cls, "#ffffff")
