"""Edges along a ray from the LiDAR: where the scan's data ends, not where a roof does.

A region a scanning LiDAR returned nothing from is bounded by rays from the sensor: the
shadow of a taller building, a sector the scanner did not sweep or lost. Where a roof
runs into such a region, its alpha shape ends in a straight edge that points at the
sensor, and nothing is seen beyond it, which is also how a real roof edge looks when
the ground below is out of range. Seen from above, a real edge rarely lies on a line
through the sensor; a shadow's edge always does. So a straight run of such edges at
least ``min_length_m`` long, within ``lateral_m`` of one ray and on a line that passes
within ``sensor_m`` of the sensor, is taken for the scan's edge and dropped. (Where a
real wall crosses such a ray, the few of its edges near the crossing go with it.)
"""

from __future__ import annotations

import numpy as np

BEARING_STEP_DEG = 0.5


def on_shadow_rays(
    edges: np.ndarray,
    sensor_xy,
    min_length_m: float = 3.0,
    lateral_m: float = 0.4,
    sensor_m: float = 0.5,
    max_angle_deg: float = 25.0,
) -> np.ndarray:
    """True for the (E, 2, 2) edges that lie on a straight run along a ray from ``sensor_xy``."""
    out = np.zeros(len(edges), bool)
    if len(edges) < 2:
        return out
    s = np.asarray(sensor_xy, float)[:2]
    mid = edges.mean(axis=1) - s
    d = edges[:, 1] - edges[:, 0]
    length = np.linalg.norm(d, axis=1)
    r = np.linalg.norm(mid, axis=1)
    ok = (length > 1e-9) & (r > 1e-6)
    radial = np.zeros(len(edges), bool)
    radial[ok] = np.abs(np.einsum("ij,ij->i", d[ok], mid[ok])) / (length[ok] * r[ok]) > np.cos(
        np.radians(max_angle_deg)
    )
    cand = np.flatnonzero(radial)
    if len(cand) < 2:
        return out
    # every ray (rows) against every candidate (columns) at once: the candidates near it
    theta = np.radians(np.arange(-180.0, 180.0, BEARING_STEP_DEG))
    u = np.column_stack([np.cos(theta), np.sin(theta)])
    pts = mid[cand]
    along = u @ pts.T
    lateral = np.abs(np.outer(u[:, 1], pts[:, 0]) - np.outer(u[:, 0], pts[:, 1]))
    near = (lateral < lateral_m) & (along > 0)
    run_m = near @ length[cand]
    extent = np.where(near, along, -np.inf).max(axis=1) - np.where(near, along, np.inf).min(axis=1)
    for k in np.flatnonzero((run_m >= min_length_m) & (extent >= min_length_m)):
        run = pts[near[k]]
        centre = run.mean(axis=0)
        axis = np.linalg.eigh((run - centre).T @ (run - centre))[1][:, -1]
        miss = abs(centre[0] * axis[1] - centre[1] * axis[0])  # the sensor (origin) from the run's line
        if miss < sensor_m:
            out[cand[near[k]]] = True
    return out
