"""The gimbaled camera (sec. 2.3.2): where a configuration puts it, where it looks, and
which surface points it images.

A configuration for surface point sP is (R, alpha, beta): the camera at
sP + R (sin a cos b, sin a sin b, cos a), alpha measured from the zenith of sP. Its axis
is tilted from the nadir towards sP by just enough to keep sP theta_0 inside the edge of
the view (eq. 2-2): nadir while alpha <= AOV/2 - theta_0, else alpha - (AOV/2 - theta_0)
off the nadir, in the vertical plane through sP. Looking as close to straight down as
the target allows is what maximizes the imaged area (eq. 2-1's "optimal orientation").

A point is imaged when it is within [R_min, R_max], inside the AOV cone about the axis,
faces the camera no more obliquely than ``incidence_max_deg``, and the sight line is
clear (``Horizon``).
"""

from __future__ import annotations

import numpy as np

from planning.coverage.horizon import Horizon
from planning.coverage.params import CameraParams
from planning.coverage.surface import SurfacePoints


def place(target_m: np.ndarray, radius_m, alpha, beta, cam: CameraParams) -> tuple[np.ndarray, np.ndarray]:
    """(positions (..., 3), unit axes (..., 3)) of configurations about ``target_m``."""
    alpha, beta = np.asarray(alpha, float), np.asarray(beta, float)
    u = np.stack([np.sin(alpha) * np.cos(beta), np.sin(alpha) * np.sin(beta), np.cos(alpha)], axis=-1)
    pos = np.asarray(target_m, float) + np.asarray(radius_m, float)[..., None] * u
    tilt = np.maximum(alpha - np.radians(cam.aov_deg / 2 - cam.theta0_deg), 0.0)
    axis = np.stack([-np.sin(tilt) * np.cos(beta), -np.sin(tilt) * np.sin(beta), -np.cos(tilt)], axis=-1)
    return pos, axis


def aim(position_m: np.ndarray, target_m: np.ndarray, cam: CameraParams) -> np.ndarray:
    """The axis of a camera at ``position_m`` keeping ``target_m`` in view as eq. 2-2 does."""
    d = np.asarray(target_m, float) - np.asarray(position_m, float)
    horiz = np.hypot(d[..., 0], d[..., 1])
    alpha = np.arctan2(horiz, -d[..., 2])  # angle of the target off the nadir
    beta = np.arctan2(-d[..., 1], -d[..., 0])  # azimuth of the camera seen from the target
    tilt = np.maximum(alpha - np.radians(cam.aov_deg / 2 - cam.theta0_deg), 0.0)
    return np.stack([-np.sin(tilt) * np.cos(beta), -np.sin(tilt) * np.sin(beta), -np.cos(tilt)], axis=-1)


def imaged(
    position_m: np.ndarray,
    axis: np.ndarray,
    surface: SurfacePoints,
    horizon: Horizon,
    cam: CameraParams,
    points: np.ndarray | None = None,
) -> np.ndarray:
    """(M, K) bool: camera m images surface point ``points[k]`` (all points if None)."""
    idx = np.arange(len(surface)) if points is None else np.asarray(points)
    p = surface.xyz_m[idx]
    v = p[None, :, :] - position_m[:, None, :]  # camera -> point
    r = np.linalg.norm(v, axis=-1)
    ok = (r >= cam.range_min_m) & (r <= cam.range_max_m)
    cos_axis = np.einsum("mkj,mj->mk", v, axis) / np.maximum(r, 1e-9)
    ok &= cos_axis >= np.cos(np.radians(cam.aov_deg / 2))
    facing = -np.einsum("mkj,kj->mk", v, surface.normal[idx]) / np.maximum(r, 1e-9)
    ok &= facing >= np.cos(np.radians(cam.incidence_max_deg))
    if ok.any():
        m, k = np.nonzero(ok)
        ok[m, k] = horizon.clear(idx[k], position_m[m])
    return ok


def view_freedom(surface: SurfacePoints, horizon: Horizon, cam: CameraParams) -> np.ndarray:
    """(N,) how many of each point's sky directions an admissible camera could image it
    from: within alpha_max of the zenith, facing the surface, clear for at least R_min."""
    zen = horizon.zeniths[:, None]
    az = horizon.azimuths[None, :]
    dirs = np.stack(
        np.broadcast_arrays(np.sin(zen) * np.cos(az), np.sin(zen) * np.sin(az), np.cos(zen)), axis=-1
    )
    ok = (horizon.t_hit >= cam.range_min_m) & (zen <= np.radians(cam.alpha_max_deg))[None]
    ok &= np.einsum("zaj,nj->nza", dirs, surface.normal) >= np.cos(np.radians(cam.incidence_max_deg))
    return ok.sum(axis=(1, 2))


def reachable(surface: SurfacePoints, horizon: Horizon, cam: CameraParams) -> np.ndarray:
    """True for points some admissible camera could image (``view_freedom`` > 0)."""
    return view_freedom(surface, horizon, cam) > 0
