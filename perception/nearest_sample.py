"""The nearest map-outline sample of any point, by table lookup.

ICP pairs every scan sample with the nearest map sample at every iteration, about 90
times a match. A k-d tree query costs 0.2 ms each (20 of the matcher's 57 ms at the
thesis's 33.6k points); this is a discrete Voronoi diagram of the map's samples on a
raster at their own spacing, built once per match by OpenCV's distance transform with
pixel labels (2.5 ms), after which a query is an array lookup. The sample found is the
nearest or one at most two cells farther (two samples rounded into one cell keep the
first); its distance is then computed exactly, so the gate is exact. Along a wall the
neighbours of the nearest sample lie on its line, so point-to-line ICP is unchanged.
Written here because neither scipy nor OpenCV offers a nearest-neighbour lookup of this
kind; OpenCV provides the Voronoi diagram it rests on.
"""

from __future__ import annotations

import cv2
import numpy as np

from planning.columns import column_max, column_min


class NearestSample:
    """Answers ``query(points, distance_upper_bound)`` as ``scipy.spatial.cKDTree`` does:
    (distance, index), with ``inf`` and ``len(samples)`` where nothing is within the bound."""

    def __init__(self, xy_m: np.ndarray, cell_m: float, reach_m: float):
        self.xy_m = np.asarray(xy_m, float)
        self.cell_m = cell_m
        self.lo = column_min(self.xy_m) - reach_m
        cols, rows = np.ceil((column_max(self.xy_m) + reach_m - self.lo) / cell_m).astype(int) + 1
        self.shape = (int(rows), int(cols))
        c = np.floor((self.xy_m - self.lo) / cell_m).astype(np.int64)
        flat = c[:, 1] * cols + c[:, 0]
        cells, first = np.unique(flat, return_index=True)  # one sample per cell (the first)
        src = np.full(self.shape, 255, np.uint8)
        src.flat[cells] = 0
        _, labels = cv2.distanceTransformWithLabels(src, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL)
        # OpenCV numbers the zero cells 1, 2, ... in row-major order, the order of ``cells``;
        # 32-bit indices and the coordinates by column make a query a third faster
        self.sample_at = first.astype(np.int32)[labels.ravel() - 1]
        self._x, self._y = self.xy_m[:, 0].copy(), self.xy_m[:, 1].copy()

    def _nearest(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(inside the table, the sample found) for points given by coordinate. A cell's
        coordinates inside the table are non-negative, where truncating is flooring."""
        u = (x - self.lo[0]) / self.cell_m
        v = (y - self.lo[1]) / self.cell_m
        rows, cols = self.shape
        inside = (u >= 0) & (u < cols) & (v >= 0) & (v < rows)
        return inside, self.sample_at[np.where(inside, v.astype(np.int64) * cols + u.astype(np.int64), 0)]

    def query(self, points: np.ndarray, distance_upper_bound: float = np.inf):
        q = np.asarray(points, float)
        inside, j = self._nearest(q[:, 0], q[:, 1])
        d = np.hypot(q[:, 0] - self._x[j], q[:, 1] - self._y[j])
        far = ~inside | (d > distance_upper_bound)
        return np.where(far, np.inf, d), np.where(far, len(self.xy_m), j)

    def within(self, points: np.ndarray, distance_m: float) -> tuple[np.ndarray, np.ndarray]:
        """(found within ``distance_m``, the sample, 0 where none): ``query`` for a caller
        that needs only the gate, which ICP asks 30 times a match (no square roots)."""
        q = np.asarray(points, float)
        return self.within_xy(q[:, 0], q[:, 1], distance_m)

    def within_xy(self, x: np.ndarray, y: np.ndarray, distance_m: float) -> tuple[np.ndarray, np.ndarray]:
        """``within`` for points given as their x and y arrays."""
        inside, j = self._nearest(x, y)
        dx, dy = x - self._x[j], y - self._y[j]
        ok = inside & (dx * dx + dy * dy <= distance_m * distance_m)
        return ok, np.where(ok, j, 0)
