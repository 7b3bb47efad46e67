"""The scanned cloud, top down in the vehicle's frame, coloured by height, with the roof
contours the check extracted, the map's outlines brought in through the match, and the
landing zone."""

from __future__ import annotations

import numpy as np
import shapely
from textual.strip import Strip

from gcs.tui.braille import BrailleCanvas, to_strips
from gcs.tui.braille_widget import FrameWidget

CLOUD_COLOURS = ("", "#34495e", "#2980b9", "#27ae60", "#f1c40f", "#e67e22")
CONTOUR, MAP_OUTLINE, ZONE = 6, 7, 8
EXTRA = {CONTOUR: "#ffffff", MAP_OUTLINE: "#ff00ff", ZONE: "#00ff00"}


def _colour(c: int) -> str:
    return CLOUD_COLOURS[c] if c < len(CLOUD_COLOURS) else EXTRA.get(c, "#ffffff")


class CloudView(FrameWidget):
    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.xyz: np.ndarray | None = None
        self.report = None
        self.city = None

    def show(self, xyz: np.ndarray, report, city) -> None:
        self.xyz, self.report, self.city = np.asarray(xyz, float), report, city
        self.redraw()

    def draw(self, cols: int, rows: int) -> list[Strip]:
        canvas = BrailleCanvas(cols, rows)
        if self.xyz is None or not len(self.xyz):
            return [Strip.blank(cols) for _ in range(rows)]
        xy = self.xyz[:, :2]
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        scale = max((hi[0] - lo[0]) / (cols * 2 - 2), (hi[1] - lo[1]) / (rows * 4 - 4), 1e-3)
        centre = (lo + hi) / 2

        def dots(p):
            p = (np.asarray(p, float)[..., :2] - centre) / scale
            return np.stack([p[..., 0] + cols, rows * 2 - p[..., 1]], axis=-1)

        z = self.xyz[:, 2]
        band = np.clip(((z - z.min()) / max(np.ptp(z), 1e-6) * 5).astype(int) + 1, 1, 5)
        for c in range(1, 6):
            canvas.points(dots(xy[band == c]), c)
        r = self.report
        if r is not None:
            canvas.polylines([dots(e) for e in r.edges_cloud], CONTOUR, closed=False)
            if r.match is not None and self.city is not None:
                window = shapely.box(*(r.match.to_map(np.array([lo, hi])).min(axis=0) - 10),
                                     *(r.match.to_map(np.array([lo, hi])).max(axis=0) + 10))  # fmt: skip
                near = self.city.tree.query(window, predicate="intersects")
                rings = [r.match.to_cloud(np.asarray(self.city.footprints[i].exterior.coords)) for i in near]
                canvas.polylines([dots(g) for g in rings], MAP_OUTLINE)
            if r.zones:
                canvas.polylines([dots(r.zones[0].corners_cloud)], ZONE)
        return to_strips(canvas.cells(), canvas.colour, {}, _colour)
