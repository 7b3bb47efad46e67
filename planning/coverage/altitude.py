"""The thesis's camera-altitude adjustment (sec. 2.6.2, the altitude mutation): slide each
chosen camera along its own view ray - its target stays in view, straight down the same
line - to the height nearest a common cruise altitude, as long as its effective coverage
(the points no other chosen camera images) stays imaged. Level vantage points make a
loop a fixed-wing can fly within its climb limit.
"""

from __future__ import annotations

import numpy as np

from planning.coverage.camera import imaged, place
from planning.coverage.horizon import Horizon
from planning.coverage.params import CameraParams
from planning.coverage.surface import SurfacePoints
from planning.coverage.view_search import View

STEPS = 24


def level_views(
    views: list[View],
    surface: SurfacePoints,
    horizon: Horizon,
    cam: CameraParams,
    altitude_m: float | None = None,
) -> tuple[list[View], float]:
    """(adjusted views, the cruise altitude used: the median camera height unless given)."""
    if not views:
        return views, 0.0
    pos = np.array([v.position_m for v in views])
    axes = np.array([v.axis for v in views])
    seen = imaged(pos, axes, surface, horizon, cam)
    z_star = float(np.median(pos[:, 2])) if altitude_m is None else altitude_m
    out = []
    for i, v in enumerate(views):
        others = np.delete(seen, i, axis=0).any(axis=0) if len(views) > 1 else np.zeros(len(surface), bool)
        effective = np.flatnonzero(seen[i] & ~others)
        target = surface.xyz_m[v.target]
        radii = np.linspace(cam.range_min_m, cam.range_max_m, STEPS * 4)
        heights = target[2] + radii * np.cos(v.alpha)
        r = radii[np.argsort(np.abs(heights - z_star))[:STEPS]]  # nearest the cruise height first
        p, a = place(target, r, np.full(len(r), v.alpha), np.full(len(r), v.beta), cam)
        keeps = imaged(p, a, surface, horizon, cam, np.append(effective, v.target)).all(axis=1)
        k = int(np.argmax(keeps))
        out.append(
            View(v.target, float(r[k]), v.alpha, v.beta, v.fitness, p[k], a[k], v.evaluations)
            if keeps[k]
            else v
        )
    return out, z_star
