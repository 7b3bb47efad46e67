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

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import splev, splprep
from scipy.spatial import cKDTree

from planning.coverage.hazard import KeepOut, horizontal_distance_m, pushed_out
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
    """The periodic cubic spline through (or, smoothed, near) ``points``, sampled at equal
    arc length no more than 0.9 x SAMPLE_M apart."""
    closed = np.vstack([points, points[:1]])
    tck, _ = splprep(closed.T, s=len(points) * smoothing_m**2, per=1, k=3, quiet=2)
    u = np.linspace(0, 1, max(20 * len(points), 4000), endpoint=False)
    dense = np.array(splev(u, tck)).T
    arc = np.concatenate(
        [[0.0], np.cumsum(np.linalg.norm(np.diff(np.vstack([dense, dense[:1]]), axis=0), axis=1))]
    )
    n = max(int(np.ceil(arc[-1] / (SAMPLE_M * 0.9))), 8)
    u_even = np.interp(np.arange(n) * arc[-1] / n, arc, np.append(u, 1.0))
    return np.array(splev(u_even, tck)).T


def _pursuit(points: np.ndarray, radius_m: float, accept_m: float, step_m: float = 0.5) -> np.ndarray | None:
    """Fly the tour with a turn-rate limit (carrot chasing): head for the next point,
    turning no tighter than ``radius_m``, take it when within ``accept_m``, and give up on
    one the airframe would circle forever. Three laps are flown (the path settles into a
    repeating orbit) and the last, between its passes of the first point, is kept - a closed, flyable loop by
    construction that passes near every point. None if no lap closes."""
    n = len(points)
    heading = float(np.arctan2(*(points[1 % n, :2] - points[0, :2])[::-1]))
    x, y, z = (float(v) for v in points[0])
    goals = [tuple(float(v) for v in p) for p in points]
    out, marks, target = [], [], 1 % n
    limit = int(4 * np.pi * radius_m / step_m) + int(4 * accept_m / step_m)
    max_turn = step_m / radius_m
    # a step at a time in Python floats: numpy's per-call cost on scalars had made this
    # loop the paths stage's largest (8 of 19 s on the Moscow district)
    for _lap in range(3):
        for k in range(n):
            idx = (target + k) % n
            gx, gy, gz = goals[idx]
            for _ in range(limit):
                dx, dy = gx - x, gy - y
                if math.hypot(dx, dy) < accept_m:
                    break
                turn = (math.atan2(dy, dx) - heading + math.pi) % (2 * math.pi) - math.pi
                heading += min(max(turn, -max_turn), max_turn)
                x += step_m * math.cos(heading)
                y += step_m * math.sin(heading)
                z += min(max(gz - z, -step_m), step_m) * 0.2
                out.append((x, y, z))
            if idx == 0:
                marks.append(len(out))
    if len(marks) < 2 or marks[-1] - marks[-2] < 8:
        return None
    lap = np.array(out[marks[-2] : marks[-1] + int(4 * accept_m / step_m)])
    # close the lap where it comes back nearest its start, heading the same way
    h0 = lap[1, :2] - lap[0, :2]
    tail = np.arange(len(lap) // 2, len(lap) - 1)
    dist = np.linalg.norm(lap[tail, :2] - lap[0, :2], axis=1)
    heads = lap[tail + 1, :2] - lap[tail, :2]
    aligned = np.einsum("ij,j->i", heads, h0) > 0.995 * np.linalg.norm(heads, axis=1) * np.linalg.norm(h0)
    if not aligned.any():
        return None
    end = int(tail[aligned][np.argmin(dist[aligned])])
    if dist[tail == end][0] > 2 * step_m:
        return None
    return lap[:end]


def _thinned(points: np.ndarray, spacing_m: float) -> np.ndarray:
    """The tour's points, in order, each at least ``spacing_m`` from the last one kept."""
    kept = [points[0]]
    for p in points[1:]:
        if np.linalg.norm(p[:2] - kept[-1][:2]) >= spacing_m:
            kept.append(p)
    while len(kept) > 3 and np.linalg.norm(kept[-1][:2] - kept[0][:2]) < spacing_m:
        kept.pop()
    return np.array(kept)


def check_loop(
    samples: np.ndarray, uav: UavParams, clearance_fn, keep_out: KeepOut | None = None
) -> LoopCheck:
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
    if keep_out is not None:
        gap = float(horizontal_distance_m(samples, keep_out.hazards_m).min())
        if gap < keep_out.radius_m - 1e-6:
            out.append(f"passes {gap:.1f} m from a hazard < {keep_out.radius_m:g} m keep-out")
    return LoopCheck(
        float(kappa.max()), float(climb.max()), float(clearance.min()), float(samples[:, 2].min()), tuple(out)
    )


def _candidates(pts: np.ndarray, uav: UavParams, tolerance_m: float):
    """(samples, widened, smoothing) of every loop worth trying, in order of preference."""
    r = uav.turn_radius_min_m
    centre = pts[:, :2].mean(axis=0)
    # through the points; then, for a long tour through close points, a waypoint kept only
    # every few turn radii (photos for the skipped ones are taken where the loop passes)
    for spacing in (0.0, 2.0, 3.0, 4.0, 6.0):
        kept = _thinned(pts, spacing * r) if spacing else pts
        if len(kept) < 4 or (spacing and len(kept) == len(pts)):
            continue
        gap = spacing * r
        for s in (0.0, tolerance_m / 2, tolerance_m, max(gap / 2, tolerance_m), max(gap, tolerance_m)):
            yield _spline_samples(kept, s), 1.0, s
    # too tight to spline: fly it with the turn-rate limit, then smooth that (the spline
    # through a turn-rate-limited track overshoots its curvature where the turn reverses,
    # by up to half at 1.3 R, so the track flies 2.3 turn radii and more)
    for factor, accept in ((2.3, 1.0), (2.3, 2.0), (2.6, 4.0)):
        flown = _pursuit(pts, factor * r, accept * r)
        if flown is not None and len(flown) >= 16:
            yield _spline_samples(flown[::4], 0.5), 1.0, accept * r
    # widened about the tour's centre
    for widen in (1.25, 1.5, 2.0, 2.5, 3.0):
        p = pts.copy()
        p[:, :2] = centre + (pts[:, :2] - centre) * widen
        if len(p) >= 4:
            for s in (0.0, tolerance_m / 4, tolerance_m / 2, tolerance_m):
                yield _spline_samples(p, s), widen, s
    # no spline through or near the tour flies: loiter on a circle round its points
    spread = float(np.max(np.linalg.norm(pts[:, :2] - centre, axis=1)))
    for radius in (max(1.25 * r, spread), 1.5 * max(1.25 * r, spread)):
        n = max(int(np.ceil(2 * np.pi * radius / (SAMPLE_M * 0.9))), 16)
        yield _circle(centre, radius, float(pts[:, 2].mean()), n), radius / max(spread, 1e-9), 0.0


def _kept_out(samples: np.ndarray, uav: UavParams, keep_out: KeepOut) -> np.ndarray | None:
    """The loop bent round the keep-out circles it enters: the samples inside pushed onto
    the circle (a little beyond), thinned to half a turn radius, splined again (None: too
    little of it is left to spline)."""
    pushed = pushed_out(samples, keep_out.hazards_m, keep_out.radius_m + 0.5)
    kept = _thinned(pushed, uav.turn_radius_min_m / 2)
    return _spline_samples(kept, 0.0) if len(kept) >= 4 else None


def _moved_out(samples: np.ndarray, keep_out: KeepOut) -> np.ndarray:
    """The loop moved as a whole (its turns and climbs unchanged) away from the hazard it
    comes closest to, until it keeps out (a little beyond): a loiter circle round a photo
    position near a hazard is flown beside it instead."""
    gaps = np.linalg.norm(samples[:, None, :2] - keep_out.hazards_m[None, :, :2], axis=-1)
    h = keep_out.hazards_m[int(np.argmin(gaps.min(axis=0)))]
    away = samples[:, :2].mean(axis=0) - h[:2]
    away = away / np.linalg.norm(away) if np.linalg.norm(away) > 1e-9 else np.array([1.0, 0.0])
    step = keep_out.radius_m + 0.5 - gaps.min()
    for _ in range(8):  # moving off the nearest point can bring another nearer; a few rounds
        moved = samples + np.array([*(away * step), 0.0])
        deficit = keep_out.radius_m + 0.5 - horizontal_distance_m(moved, keep_out.hazards_m).min()
        if deficit <= 0:
            break
        step += deficit
    return moved


def fly_loops(
    points_m: np.ndarray,
    uav: UavParams,
    clearance_fn,
    tolerance_m: float = 8.0,
    wanted: int = 4,
    keep_out: KeepOut | None = None,
) -> list[Loop]:
    """Up to ``wanted`` loops through (or near) ``points_m`` (tour order) within every limit,
    in the order tried - through the points, thinned, flown with the turn-rate limit,
    widened, a loiter circle; the caller keeps the one whose photos cover most. If none is
    within the limits, the one breaking fewest, alone."""
    pts = np.array(points_m, float)
    pts[:, 2] = np.maximum(pts[:, 2], uav.altitude_min_m)
    found, best = [], None
    for candidate, widen, smoothing in _candidates(pts, uav, tolerance_m):
        tries = [candidate]
        if (
            keep_out is not None
            and horizontal_distance_m(candidate, keep_out.hazards_m).min() < keep_out.radius_m
        ):
            bent = _kept_out(candidate, uav, keep_out)
            tries += [bent] if bent is not None else []
            tries.append(_moved_out(candidate, keep_out))
        for samples in tries:
            chk = check_loop(samples, uav, clearance_fn, keep_out)
            length = float(np.linalg.norm(np.diff(np.vstack([samples, samples[:1]]), axis=0), axis=1).sum())
            loop = Loop(samples, length, chk, widen, smoothing)
            if chk.ok:
                found.append(loop)
            elif best is None or len(chk.violations) < len(best.check.violations):
                best = loop
        if len(found) >= wanted:
            break
    return found[:wanted] or [best]


def closest_approach_m(a_m: np.ndarray, b_m: np.ndarray) -> float:
    """The least distance between two loops' samples, by a k-d tree: the whole Singapore
    CBD's loops of 40,483 and 193,172 samples asked the pairwise difference for 175 GiB."""
    return float(cKDTree(b_m).query(a_m, k=1)[0].min())
