"""Flyable loops through the vantage points (sec. 2.6): a closed C2 cubic B-spline per UAV,
checked against the airframe and the city, repaired or refused.

The spline is scipy's periodic smoothing spline (``splprep``, k = 3, per = 1) through the
tour. Limits checked on samples at most ``SAMPLE_M`` apart: curvature <= 1 / R_min,
|climb| <= theta_max, clearance from every building and the terrain >= clearance_m,
altitude >= altitude_min. A loop too tight for the turn radius is first smoothed (the
spline may pass up to ``tolerance`` from a vantage point: the gimbal re-aims from where
the UAV is), then widened about its centre; a loop that still breaks a limit is returned
with the reason, never as if it were fine. Fewer than four points, or a tour no spline
can fly, loiter on a circle round the points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import splev, splprep

from planning.coverage.params import UavParams

SAMPLE_M = 1.0


@dataclass(frozen=True)
class LoopCheck:
    curvature_max: float  # 1/m
    climb_max_deg: float
    clearance_min_m: float
    altitude_min_m: float
    violations: tuple[str, ...]

    @property
    def ok(self) -> bool:
        return not self.violations


@dataclass(frozen=True)
class Loop:
    samples_m: np.ndarray  # (S, 3) closed: the last sample joins the first
    length_m: float
    check: LoopCheck
    widened: float  # how far the tour was scaled about its centre (1: not)
    smoothing_m: float  # how far the spline was allowed to pass from the vantage points


def _circle(centre, radius, z, n):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t), np.full(n, z)])


def _spline_samples(points: np.ndarray, smoothing_m: float) -> np.ndarray:
    closed = np.vstack([points, points[:1]])
    tck, _ = splprep(closed.T, s=len(points) * smoothing_m**2, per=1, k=3, quiet=2)
    rough = np.array(splev(np.linspace(0, 1, 2000, endpoint=False), tck)).T
    length = np.linalg.norm(np.diff(np.vstack([rough, rough[:1]]), axis=0), axis=1).sum()
    n = max(int(np.ceil(length / (SAMPLE_M * 0.9))), 8)
    return np.array(splev(np.linspace(0, 1, n, endpoint=False), tck)).T


def check_loop(samples: np.ndarray, uav: UavParams, clearance_fn) -> LoopCheck:
    # curvature as the turn between consecutive steps per metre: unlike |r' x r''| / |r'|^3
    # it also sees a loop that folds back on itself along a line (a cusp)
    step = np.diff(np.vstack([samples, samples[:1]]), axis=0)
    nxt = np.roll(step, -1, axis=0)
    ls, ln = np.linalg.norm(step, axis=1), np.linalg.norm(nxt, axis=1)
    cos_turn = np.einsum("ij,ij->i", step, nxt) / np.maximum(ls * ln, 1e-12)
    kappa = np.arccos(np.clip(cos_turn, -1, 1)) / np.maximum((ls + ln) / 2, 1e-9)
    climb = np.degrees(np.arctan2(np.abs(step[:, 2]), np.hypot(step[:, 0], step[:, 1])))
    clearance = clearance_fn(samples)
    out = []
    if kappa.max() > 1 / uav.turn_radius_min_m + 1e-6:
        out.append(f"turn radius {1 / kappa.max():.1f} m < {uav.turn_radius_min_m:g} m")
    if climb.max() > uav.climb_max_deg + 1e-6:
        out.append(f"climb/dive {climb.max():.1f} deg > {uav.climb_max_deg:g} deg")
    if clearance.min() < uav.clearance_m - 1e-6:
        out.append(f"clearance {clearance.min():.1f} m < {uav.clearance_m:g} m")
    if samples[:, 2].min() < uav.altitude_min_m - 1e-6:
        out.append(f"altitude {samples[:, 2].min():.1f} m < {uav.altitude_min_m:g} m")
    return LoopCheck(
        float(kappa.max()), float(climb.max()), float(clearance.min()), float(samples[:, 2].min()), tuple(out)
    )


def fly_loop(points_m: np.ndarray, uav: UavParams, clearance_fn, tolerance_m: float = 8.0) -> Loop:
    """The loop through ``points_m`` (tour order), repaired towards the limits."""
    pts = np.array(points_m, float)
    pts[:, 2] = np.maximum(pts[:, 2], uav.altitude_min_m)
    centre = pts[:, :2].mean(axis=0)
    best = None
    for widen in (1.0, 1.25, 1.5, 2.0, 2.5, 3.0):
        p = pts.copy()
        p[:, :2] = centre + (pts[:, :2] - centre) * widen
        if len(p) < 4:
            radius = max(
                1.25 * uav.turn_radius_min_m, float(np.max(np.linalg.norm(p[:, :2] - centre, axis=1)))
            )
            n = max(int(np.ceil(2 * np.pi * radius / (SAMPLE_M * 0.9))), 16)
            samples = _circle(centre, radius, float(p[:, 2].mean()), n)
            trials = [(samples, 0.0)]
        else:
            trials = [
                (_spline_samples(p, s), s) for s in (0.0, tolerance_m / 4, tolerance_m / 2, tolerance_m)
            ]
        for samples, s in trials:
            chk = check_loop(samples, uav, clearance_fn)
            length = float(np.linalg.norm(np.diff(np.vstack([samples, samples[:1]]), axis=0), axis=1).sum())
            loop = Loop(samples, length, chk, widen, s)
            if chk.ok:
                return loop
            if best is None or len(chk.violations) < len(best.check.violations):
                best = loop
    # a tour no spline through (or near) it can fly: loiter on a circle round its points
    z = float(pts[:, 2].mean())
    spread = float(np.max(np.linalg.norm(pts[:, :2] - centre, axis=1)))
    for radius in (
        max(1.25 * uav.turn_radius_min_m, spread),
        1.5 * max(1.25 * uav.turn_radius_min_m, spread),
    ):
        n = max(int(np.ceil(2 * np.pi * radius / (SAMPLE_M * 0.9))), 16)
        samples = _circle(centre, radius, z, n)
        chk = check_loop(samples, uav, clearance_fn)
        loop = Loop(samples, float(2 * np.pi * radius), chk, radius / max(spread, 1e-9), 0.0)
        if chk.ok:
            return loop
    return best
