"""The lowest and highest LiDAR return per square of a scan: what was seen where.

Used twice: to tell a roof edge from the end of the scan (``perception.contour``), and to
check a candidate match against the raw heights (``perception.matching``): where the map
says a roof ends, the scan should show a step.
"""

from __future__ import annotations

import numpy as np

from planning.columns import column_max, column_min


class HeightGrid:
    """Lowest and highest return per ``cell_m`` square of a whole scan (every point, not
    just roofs): what the LiDAR saw beside a roof."""

    def __init__(self, xyz: np.ndarray, cell_m: float):
        self.cell_m = cell_m
        self.lo = np.floor(column_min(xyz[:, :2]) / cell_m).astype(np.int64)
        c = np.floor(xyz[:, :2] / cell_m).astype(np.int64) - self.lo
        self.shape = tuple(int(v) + 1 for v in column_max(c))
        flat = c[:, 0] * self.shape[1] + c[:, 1]
        self.z_min = np.full(self.shape[0] * self.shape[1], np.inf)
        self.z_max = np.full(self.shape[0] * self.shape[1], -np.inf)
        np.minimum.at(self.z_min, flat, xyz[:, 2])
        np.maximum.at(self.z_max, flat, xyz[:, 2])
        self.ground_z_m = float(np.percentile(xyz[:, 2], 2))

    def at(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lowest, highest) z in the cells of (..., 2) points; (inf, -inf) where nothing was
        seen. By coordinate: numpy strides over pairs several times slower."""
        cx = np.floor(xy[..., 0] / self.cell_m).astype(np.int64) - self.lo[0]
        cy = np.floor(xy[..., 1] / self.cell_m).astype(np.int64) - self.lo[1]
        inside = (cx >= 0) & (cx < self.shape[0]) & (cy >= 0) & (cy < self.shape[1])
        flat = np.where(inside, cx * self.shape[1] + cy, 0)
        return np.where(inside, self.z_min[flat], np.inf), np.where(inside, self.z_max[flat], -np.inf)
