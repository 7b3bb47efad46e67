"""What each surface point can see: the distance to the first obstacle along a grid of
directions over its sky, from one batched Open3D ray cast.

A camera at c sees surface point s when the segment s -> c is clear. Instead of casting
that segment for every (camera, point) pair a planner tries - millions for a swarm - each
point's sky is cast once on a grid of zenith x azimuth directions, and a pair is looked
up: clear when the obstacle distance at every corner of the direction's grid cell is
beyond the camera. Taking the corners' minimum errs towards "blocked", so the planner
never counts on a view the grid only half saw; the plan's coverage is then re-verified by
exact ray casts (``planning.coverage.verify``), which is the number reported.
"""

from __future__ import annotations

import numpy as np

from planning.city.mesh import TriangleMesh, city_mesh
from planning.city.model import City
from planning.visibility import SightLines

LIFT_M = 0.05  # rays start this far off the surface
CHUNK_RAYS = 2_000_000


def scene_mesh(city: City) -> TriangleMesh:
    """Buildings and, when there is a DEM, its terrain as triangles."""
    mesh = city_mesh(city)
    if city.terrain is None:
        return mesh
    t = city.terrain
    rows, cols = t.heights_m.shape
    jj, ii = np.meshgrid(np.arange(cols), np.arange(rows))
    v = np.column_stack(
        [t.origin_m[0] + jj.ravel() * t.cell_m, t.origin_m[1] + ii.ravel() * t.cell_m, t.heights_m.ravel()]
    )
    idx = np.arange(rows * cols).reshape(rows, cols)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    tris = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])]) + len(mesh.vertices)
    return TriangleMesh(
        np.concatenate([mesh.vertices, v]),
        np.concatenate([mesh.triangles, tris]),
        np.concatenate([mesh.building, np.full(len(tris), -1)]),
    )


class Horizon:
    def __init__(self, points_m: np.ndarray, normals: np.ndarray, sight: SightLines, step_deg: float = 3.0):
        self.step = np.radians(step_deg)
        self.zeniths = np.arange(0.0, np.pi / 2 + 1e-9, self.step)
        self.azimuths = np.arange(0.0, 2 * np.pi - 1e-9, self.step)
        zen, az = np.meshgrid(self.zeniths, self.azimuths, indexing="ij")
        dirs = np.stack([np.sin(zen) * np.cos(az), np.sin(zen) * np.sin(az), np.cos(zen)], axis=-1).reshape(
            -1, 3
        )
        self.origins = points_m + normals * LIFT_M
        n, k = len(points_m), len(dirs)
        t = np.empty((n, k), np.float32)
        per = max(CHUNK_RAYS // k, 1)
        for i in range(0, n, per):  # chunks of points, each one batched cast
            chunk = self.origins[i : i + per]
            rays = np.empty((len(chunk), k, 6), np.float32)  # laid out in place: no float64 copies
            rays[:, :, :3] = chunk[:, None, :]
            rays[:, :, 3:] = dirs[None]
            t[i : i + per] = sight.cast(rays.reshape(-1, 6)).reshape(-1, k)
        self.t_hit = t.reshape(n, len(self.zeniths), len(self.azimuths))

    @classmethod
    def of_hits(
        cls, points_m: np.ndarray, normals: np.ndarray, t_hit: np.ndarray, step_deg: float
    ) -> Horizon:
        """A horizon from skies cast elsewhere (a tiled plan's workers), ``t_hit`` in the
        layout ``__init__`` makes: (points, zeniths, azimuths)."""
        h = cls.__new__(cls)
        h.step = np.radians(step_deg)
        h.zeniths = np.arange(0.0, np.pi / 2 + 1e-9, h.step)
        h.azimuths = np.arange(0.0, 2 * np.pi - 1e-9, h.step)
        if t_hit.shape != (len(points_m), len(h.zeniths), len(h.azimuths)):
            raise ValueError(
                f"skies of shape {t_hit.shape} do not fit {len(points_m)} points at {step_deg} deg"
            )
        h.origins = points_m + normals * LIFT_M
        h.t_hit = t_hit
        return h

    @staticmethod
    def sky_bytes(step_deg: float) -> int:
        """What one point's sky takes (float32 per direction), for sizing the traffic."""
        step = np.radians(step_deg)
        return 4 * len(np.arange(0.0, np.pi / 2 + 1e-9, step)) * len(np.arange(0.0, 2 * np.pi - 1e-9, step))

    @property
    def rays_cast(self) -> int:
        return int(self.t_hit.size)

    def clear(self, point_idx: np.ndarray, cam_m: np.ndarray) -> np.ndarray:
        """Is the view from surface point ``point_idx[i]`` to ``cam_m[i]`` clear? (broadcasts)"""
        d = cam_m - self.origins[point_idx]
        r = np.linalg.norm(d, axis=-1)
        zen = np.arccos(np.clip(d[..., 2] / np.maximum(r, 1e-9), -1, 1))
        az = np.arctan2(d[..., 1], d[..., 0]) % (2 * np.pi)
        above = zen <= self.zeniths[-1]
        zi = np.minimum((zen / self.step).astype(int), len(self.zeniths) - 2)
        ai = (az / self.step).astype(int) % len(self.azimuths)
        a1 = (ai + 1) % len(self.azimuths)
        t = self.t_hit
        m = np.minimum(
            np.minimum(t[point_idx, zi, ai], t[point_idx, zi, a1]),
            np.minimum(t[point_idx, zi + 1, ai], t[point_idx, zi + 1, a1]),
        )
        return above & (m >= r)
