"""The independent coverage check: from where each photo is taken (on the flown loop) and
where the gimbal points, which surface points does the camera image?

Exact segment ray casts (``planning.visibility.SightLines``), the camera's range, angle of
view and incidence limit: nothing shared with the planner's approximate visibility map.
This is the coverage number a plan reports.
"""

from __future__ import annotations

import numpy as np

from planning.columns import row_norm
from planning.coverage.params import CameraParams
from planning.coverage.surface import SurfacePoints
from planning.visibility import SightLines

LIFT_M = 0.05


def verified_coverage(
    positions_m: np.ndarray, axes: np.ndarray, surface: SurfacePoints, sight: SightLines, cam: CameraParams
) -> np.ndarray:
    """(M, N) bool: photo m images surface point n. Only the points of the surface's cells
    each camera's cone can reach are tested (``surface_cells``), by the same tests."""
    out = np.zeros((len(positions_m), len(surface)), bool)
    cells = surface.cells
    cos_aov, cos_inc = np.cos(np.radians(cam.aov_deg / 2)), np.cos(np.radians(cam.incidence_max_deg))
    for m, (c, a) in enumerate(zip(positions_m, axes, strict=True)):
        near = cells.candidates(c, a, cam.aov_deg / 2, cam.range_max_m)
        v = surface.xyz_m[near] - c
        r = row_norm(v)
        cand = (r >= cam.range_min_m) & (r <= cam.range_max_m)
        cand &= v @ a >= cos_aov * r
        cand &= -np.einsum("ij,ij->i", v, surface.normal[near]) >= cos_inc * r
        idx = near[cand]
        if len(idx):
            lifted = surface.xyz_m[idx] + surface.normal[idx] * LIFT_M
            out[m, idx] = sight.clear(lifted, np.broadcast_to(c, (len(idx), 3)))
    return out
