"""The independent coverage check: from where each photo is taken (on the flown loop) and
where the gimbal points, which surface points does the camera image?

Exact segment ray casts (``planning.visibility.SightLines``), the camera's range, angle of
view and incidence limit: nothing shared with the planner's approximate visibility map.
This is the coverage number a plan reports.
"""

from __future__ import annotations

import numpy as np

from planning.coverage.params import CameraParams
from planning.coverage.surface import SurfacePoints
from planning.visibility import SightLines

LIFT_M = 0.05


def verified_coverage(
    positions_m: np.ndarray, axes: np.ndarray, surface: SurfacePoints, sight: SightLines, cam: CameraParams
) -> np.ndarray:
    """(M, N) bool: photo m images surface point n."""
    out = np.zeros((len(positions_m), len(surface)), bool)
    lifted = surface.xyz_m + surface.normal * LIFT_M
    for m, (c, a) in enumerate(zip(positions_m, axes, strict=True)):
        v = surface.xyz_m - c
        r = np.linalg.norm(v, axis=1)
        cand = (r >= cam.range_min_m) & (r <= cam.range_max_m)
        cand &= v @ a >= np.cos(np.radians(cam.aov_deg / 2)) * r
        cand &= -np.einsum("ij,ij->i", v, surface.normal) >= np.cos(np.radians(cam.incidence_max_deg)) * r
        idx = np.flatnonzero(cand)
        if len(idx):
            out[m, idx] = sight.clear(lifted[idx], np.broadcast_to(c, (len(idx), 3)))
    return out
