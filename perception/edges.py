"""Outlines as oriented samples: points along roof edges with the outward normal of the roof.

Both sides of the match are brought to this form. The scan's come from the alpha-shape
boundary (each edge directed with its roof on the left, so the outward normal is on the
right). The map's come from a raster of the roofs the scan can see: each footprint is
painted with its id, lowest first, and an edge is drawn between two neighbouring pixels
wherever a roof ends - at open ground, at a building outside the scan's altitude band,
or at a roof more than ``step_m`` higher or lower. Adjoining footprints of one height are
one roof to a LiDAR, so no edge is drawn between them, but a step between two roof
levels gives an edge on each, facing opposite ways, exactly as the scan sees it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import cv2
import numpy as np

from planning.city.model import City
from planning.city.raster import RasterFrame, footprint_labels
from planning.columns import row_norm


@dataclass(frozen=True)
class OrientedEdges:
    xy_m: np.ndarray  # (N, 2) sample points
    normal: np.ndarray  # (N, 2) unit outward normals of the roof
    length_m: np.ndarray  # (N,) outline length each sample stands for
    # (N,) map samples on the lower roof of a step, facing the taller one (None: unknown)
    below_step: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.xy_m)

    @property
    def total_m(self) -> float:
        return float(self.length_m.sum())

    def angle_rad(self) -> np.ndarray:
        return np.arctan2(self.normal[:, 1], self.normal[:, 0])

    def subset(self, mask: np.ndarray) -> OrientedEdges:
        below = self.below_step[mask] if self.below_step is not None else None
        return OrientedEdges(self.xy_m[mask], self.normal[mask], self.length_m[mask], below)

    def pushed_out(self, distance_m: float) -> OrientedEdges:
        """The samples moved ``distance_m`` along their outward normals."""
        return replace(self, xy_m=self.xy_m + self.normal * distance_m)

    def transformed(self, yaw_deg: float, t_m=(0.0, 0.0), scale: float = 1.0) -> OrientedEdges:
        c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
        rot = np.array([[c, -s], [s, c]])
        return OrientedEdges(
            scale * self.xy_m @ rot.T + np.asarray(t_m, float),
            self.normal @ rot.T,
            scale * self.length_m,
            self.below_step,
        )


def from_segments(segments: np.ndarray, spacing_m: float) -> OrientedEdges:
    """Samples every ``spacing_m`` along (E, 2, 2) segments directed with the roof on their left."""
    if not len(segments):
        return OrientedEdges(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    a, b = segments[:, 0], segments[:, 1]
    d = b - a
    length = row_norm(d)
    ok = length > 1e-9
    a, d, length = a[ok], d[ok], length[ok]
    n_per = np.maximum(1, np.ceil(length / spacing_m).astype(int))
    seg = np.repeat(np.arange(len(a)), n_per)
    k = np.arange(len(seg)) - np.repeat(np.cumsum(n_per) - n_per, n_per)
    frac = (k + 0.5) / n_per[seg]
    xy = a[seg] + d[seg] * frac[:, None]
    unit = d / length[:, None]
    normal = np.column_stack([unit[:, 1], -unit[:, 0]])[seg]  # right of the direction = outward
    return OrientedEdges(xy, normal, (length / n_per)[seg])


def from_map(
    city: City,
    bounds_m: tuple[float, float, float, float],
    resolution_m: float,
    top_band_m: tuple[float, float],
    step_m: float = 1.5,
    opening_px: int = 1,
) -> OrientedEdges:
    """Roof-edge samples of the map inside ``bounds_m`` for roofs whose top is in ``top_band_m``."""
    frame = RasterFrame.covering(bounds_m, resolution_m)
    labels, tops = footprint_labels(city, frame, opening_px)
    lo, hi = top_band_m
    roof_label = (tops > lo) & (tops < hi)  # labels index tops; 0 is open ground at -inf
    # only pixels on a label boundary can start an edge (dilation and erosion differ there);
    # the raster's passes are OpenCV's, which run beside the scan's work (no GIL), and the
    # heights are read only at those pixels
    f = labels.astype(np.uint16 if len(tops) <= 65536 else np.float32)  # OpenCV morphology on 16 bits
    kernel = np.ones((3, 3), np.uint8)
    cand = cv2.compare(cv2.dilate(f, kernel), cv2.erode(f, kernel), cv2.CMP_NE)
    found = cv2.findNonZero(cand)  # x, y in row-major order, as np.nonzero's
    found = np.zeros((0, 2), np.int32) if found is None else found.reshape(-1, 2)
    rows, cols = found[:, 1].astype(np.intp), found[:, 0].astype(np.intp)
    on_roof = roof_label[labels[rows, cols]]
    rows, cols = rows[on_roof], cols[on_roof]
    n_rows, n_cols = labels.shape
    pts, normals, sides, below = [], [], [], []
    for dr, dc in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        qr, qc = rows + dr, cols + dc
        inside = (qr >= 0) & (qr < n_rows) & (qc >= 0) & (qc < n_cols)
        r, c, qr, qc = rows[inside], cols[inside], qr[inside], qc[inside]
        lp, lq = labels[r, c], labels[qr, qc]
        hp, hq, q_roof = tops[lp], tops[lq], roof_label[lq]
        edge = (lp != lq) & (~q_roof | (np.abs(hp - hq) > step_m))
        pts.append(frame.to_metric(np.column_stack([c[edge] + dc / 2, r[edge] + dr / 2])))  # between p and q
        normals.append(np.tile([dc, -dr], (int(edge.sum()), 1)).astype(float))  # rows grow southward
        sides.append(lp[edge])
        below.append((q_roof & (hq > hp))[edge])
    xy = np.concatenate(pts)
    raw = np.concatenate(normals)
    if not len(xy):
        return OrientedEdges(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    normal = _smoothed_normals(xy, raw, resolution_m, np.concatenate(sides))
    # OpenCV fills a pixel when its centre is within half a pixel of the polygon (a span's
    # ends are rounded outward), so the filled outline lies half a pixel outside the
    # footprint on average (0.046 m measured at 0.1 m, for random placements): move back
    xy = xy - normal * (0.5 * resolution_m)
    return OrientedEdges(xy, normal, np.full(len(xy), resolution_m), np.concatenate(below))


def _smoothed_normals(
    xy: np.ndarray, raw: np.ndarray, resolution_m: float, side: np.ndarray, sigma_m: float = 0.2
) -> np.ndarray:
    """Pixel-step normals (four directions) averaged over ``sigma_m``, so a diagonal wall
    reads as diagonal, not as a staircase. The average is taken on a raster of cells
    ``sigma_m`` wide (a quarter of the pixels of the edge raster at 0.1 m, the same
    directions), blurred by one cell, for each roof (``side``, the label of the roof a
    sample bounds) on its own: where two roofs of different heights meet, each has a
    sample facing the other, and averaged together the two cancel to noise."""
    cell = max(sigma_m, resolution_m)
    # every roof on a raster of its own, laid side by side in one image (three empty cells
    # around each, wider than the blur's reach), so one blur serves them all
    order = np.argsort(side, kind="stable")
    starts = np.flatnonzero(np.r_[True, np.diff(side[order]) != 0])
    roof = np.empty(len(side), np.intp)
    roof[order] = np.repeat(np.arange(len(starts)), np.diff(np.r_[starts, len(side)]))
    sx, sy = xy[order, 0], xy[order, 1]
    origin = np.column_stack([np.minimum.reduceat(sx, starts), np.minimum.reduceat(sy, starts)]) - 3 * cell
    cr = np.floor((xy - origin[roof]) / cell).astype(int)
    span = (
        np.column_stack(
            [np.maximum.reduceat(cr[order, 0], starts), np.maximum.reduceat(cr[order, 1], starts)]
        )
        + 4
    )
    left = np.r_[0, np.cumsum(span[:, 0])[:-1]]
    cols, rows = int(span[:, 0].sum()), int(span[:, 1].max())
    flat = cr[:, 1] * cols + cr[:, 0] + left[roof]
    field = np.empty((rows * cols, 2), np.float32)
    for k in range(2):
        field[:, k] = np.bincount(flat, raw[:, k], rows * cols)
    sigma_px = sigma_m / cell
    size = 2 * int(np.ceil(2 * sigma_px)) + 1  # +-2 sigma: the tails change no direction
    field = cv2.GaussianBlur(field.reshape(rows, cols, 2), (size, size), sigma_px).reshape(-1, 2)
    n = field[flat].astype(float)
    norm = row_norm(n)
    bad = norm < 1e-6
    n[bad] = raw[bad]
    norm[bad] = 1.0
    return n / norm[:, None]
