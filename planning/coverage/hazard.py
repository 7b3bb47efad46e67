"""Hazard exposure of a path (eq. 2-6), both of the thesis's variants.

``exposure``: the integral of k / S(x)^4 along the path, S the distance to each hazard
(summed over hazards), by the trapezoid rule on the path samples; S is floored at 1 m so a
pass over a hazard is very costly but finite. ``closeness``: max over the path and the
hazards of 1 / d. Both are minimized; lower is safer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planning.coverage.params import HazardFitness

K_EXPOSURE = 1.0e4
S_FLOOR_M = 1.0
# the loops keep this much further out than a keep-out circle, so that the straight legs
# an autopilot flies between their waypoints (chords of the loop) stay outside it too
KEEP_OUT_MARGIN_M = 3.0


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


def path_hazard(samples_m: np.ndarray, hazards_m, kind: HazardFitness) -> float:
    if kind is HazardFitness.EXPOSURE:
        return exposure(samples_m, hazards_m)
    return closeness(samples_m, hazards_m)


@dataclass(frozen=True)
class KeepOut:
    """Hazards views and loops must stay ``radius_m`` from, horizontally (a fence's cylinders)."""

    hazards_m: np.ndarray  # (H, 3)
    radius_m: float

    def outside(self, positions_m: np.ndarray) -> np.ndarray:
        return (
            horizontal_distance_m(np.asarray(positions_m, float).reshape(-1, 3), self.hazards_m)
            >= self.radius_m
        )


def horizontal_distance_m(samples_m: np.ndarray, hazards_m) -> np.ndarray:
    """(S,) horizontal distance of each sample to the nearest hazard (inf without hazards)."""
    h = np.asarray(hazards_m, float).reshape(-1, 3)
    if not len(h):
        return np.full(len(samples_m), np.inf)
    return np.linalg.norm(samples_m[:, None, :2] - h[None, :, :2], axis=-1).min(axis=1)


def pushed_out(samples_m: np.ndarray, hazards_m, radius_m: float) -> np.ndarray:
    """``samples_m`` with every sample closer than ``radius_m`` (horizontally) to a hazard
    moved radially out onto that circle; heights kept."""
    out = np.array(samples_m, float)
    for h in np.asarray(hazards_m, float).reshape(-1, 3):
        d = out[:, :2] - h[:2]
        r = np.linalg.norm(d, axis=1)
        inside = r < radius_m
        if inside.any():
            direction = np.where(
                r[inside, None] > 1e-9, d[inside] / np.maximum(r[inside, None], 1e-9), [1.0, 0.0]
            )
            out[inside, :2] = h[:2] + direction * radius_m
    return out


def hazard_positions(city) -> np.ndarray:
    """The city's hazards as an (n, 3) array in the map frame (n may be 0)."""
    return np.array([h.position_m for h in city.hazards], float).reshape(-1, 3)
