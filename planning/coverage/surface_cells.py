"""The surface points grouped by the square they lie in, to find what a camera can image
without testing every point of a city for every photo.

The coverage check (``verify.verified_coverage``) tested every surface point's range, view
angle and incidence for every photo: on the Moscow district the loops' photos and repairs
spent most of their time there, and it grows with the whole surface, not with what one
camera sees. Here each square column of ``cell_m`` holds its points' bounding sphere; a
sphere the camera's cone (half-angle ``aov/2``, out to its range) cannot touch holds no
point the camera images, so only the points of the spheres it may touch are tested, by
the same tests. Conservative by construction: the result is the same, point for point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planning.columns import column_min, row_norm


@dataclass(frozen=True)
class SurfaceCells:
    order: np.ndarray  # (N,) point indices, grouped by cell
    start: np.ndarray  # (C + 1,) where each cell's points begin in ``order``
    centre_m: np.ndarray  # (C, 3) the centre of each cell's bounding sphere
    radius_m: np.ndarray  # (C,)

    @classmethod
    def of(cls, xyz_m: np.ndarray, cell_m: float = 10.0) -> SurfaceCells:
        if not len(xyz_m):
            return cls(np.zeros(0, np.intp), np.zeros(1, np.intp), np.zeros((0, 3)), np.zeros(0))
        key = np.floor(xyz_m[:, :2] / cell_m).astype(np.int64)
        key -= column_min(key)
        flat = key[:, 0] * (int(key[:, 1].max()) + 1) + key[:, 1]
        order = np.argsort(flat, kind="stable")
        counts = np.unique(flat[order], return_counts=True)[1]
        start = np.r_[0, np.cumsum(counts)]
        cell = np.repeat(np.arange(len(counts)), counts)
        pts = xyz_m[order]
        lo = np.column_stack([np.minimum.reduceat(pts[:, k], start[:-1]) for k in range(3)])
        hi = np.column_stack([np.maximum.reduceat(pts[:, k], start[:-1]) for k in range(3)])
        centre = (lo + hi) / 2
        reach = row_norm(pts - centre[cell])
        radius = np.maximum.reduceat(reach, start[:-1]) * (1 + 1e-9) + 1e-9
        return cls(order, start, centre, radius)

    def candidates(
        self, camera_m: np.ndarray, axis: np.ndarray, half_angle_deg: float, range_m: float
    ) -> np.ndarray:
        """Indices (sorted) of the points in every cell whose sphere the camera's cone may touch."""
        v = self.centre_m - camera_m
        dist = row_norm(v)
        a = np.asarray(axis, float) / max(float(np.linalg.norm(axis)), 1e-12)
        cos_off = np.clip((v @ a) / np.maximum(dist, 1e-12), -1.0, 1.0)
        off_deg = np.degrees(np.arccos(cos_off))
        # the sphere's angular radius as seen from the camera (all directions if it holds it)
        inside = dist <= self.radius_m
        spread_deg = np.degrees(np.arcsin(np.clip(self.radius_m / np.maximum(dist, 1e-12), 0.0, 1.0)))
        near = (dist - self.radius_m <= range_m) & (inside | (off_deg <= half_angle_deg + spread_deg + 1e-6))
        cells = np.flatnonzero(near)
        if not len(cells):
            return np.zeros(0, np.intp)
        lengths = self.start[cells + 1] - self.start[cells]
        offsets = np.repeat(self.start[cells] - np.r_[0, np.cumsum(lengths)[:-1]], lengths)
        return np.sort(self.order[np.arange(int(lengths.sum())) + offsets])
