"""Hazard exposure of a path (eq. 2-6), both of the thesis's variants.

``exposure``: the integral of k / S(x)^4 along the path, S the distance to each hazard
(summed over hazards), by the trapezoid rule on the path samples; S is floored at 1 m so a
pass over a hazard is very costly but finite. ``closeness``: max over the path and the
hazards of 1 / d. Both are minimized; lower is safer.
"""

from __future__ import annotations

import numpy as np

K_EXPOSURE = 1.0e4
S_FLOOR_M = 1.0


def _distances(samples_m: np.ndarray, hazards_m: np.ndarray) -> np.ndarray:
    return np.maximum(np.linalg.norm(samples_m[:, None, :] - hazards_m[None], axis=-1), S_FLOOR_M)


def exposure(samples_m: np.ndarray, hazards_m, closed: bool = True) -> float:
    h = np.asarray(hazards_m, float).reshape(-1, 3)
    if not len(h) or len(samples_m) < 2:
        return 0.0
    pts = np.vstack([samples_m, samples_m[:1]]) if closed else samples_m
    f = (K_EXPOSURE / _distances(pts, h) ** 4).sum(axis=1)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * seg))


def closeness(samples_m: np.ndarray, hazards_m) -> float:
    h = np.asarray(hazards_m, float).reshape(-1, 3)
    if not len(h) or not len(samples_m):
        return 0.0
    return float((1.0 / _distances(samples_m, h)).max())


def path_hazard(samples_m: np.ndarray, hazards_m, kind: str) -> float:
    if kind == "exposure":
        return exposure(samples_m, hazards_m)
    if kind == "min_distance":
        return closeness(samples_m, hazards_m)
    raise ValueError(f"hazard fitness {kind!r} is not 'exposure' or 'min_distance'")
