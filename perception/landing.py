"""Vetting a landing zone in the scan (thesis sec. 4.6): locate it, fit a plane, judge it.

The zone's corners come from the map through the match (``MatchResult.to_cloud``, the
inverse of eq. 4-8/4-9). A plane is fitted by SVD to the scan points inside the
zone, refitted without the points that stand off it (roof furniture must not tilt the
plane), and the zone is feasible when its inclination (from the z component of the
normal, as eq. 4-10 has it) and roughness (RMS distance to the plane) are under their
limits, no obstacle stands above it, and enough points cover it to say so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from planning.errors import InputError
from planning.param_bounds import Bounded, within


@dataclass(frozen=True)
class LandingParams(Bounded):
    inclination_max_deg: float = within(20.0, 0, 90)
    roughness_max_mm: float = within(20.0, 0, 1000)
    obstacle_height_m: float = within(0.15, 0.01, 10)
    min_points: int = within(30, 3, 1000000)


@dataclass(frozen=True)
class ZoneVerdict:
    index: int
    corners_cloud: np.ndarray  # (4, 2)
    points: int
    inclination_deg: float
    roughness_mm: float
    obstacle_points: int
    feasible: bool
    reason: str
    surface_z_m: float = float("nan")  # the median height of its points, in the cloud's frame

    def as_dict(self) -> dict:
        return {
            "index": self.index,
            "corners_cloud": np.round(self.corners_cloud, 3).tolist(),
            "points": self.points,
            "inclination_deg": round(self.inclination_deg, 2),
            "roughness_mm": round(self.roughness_mm, 1),
            "obstacle_points": self.obstacle_points,
            "feasible": self.feasible,
            "reason": self.reason,
        }


MIN_ZONE_AREA_M2 = 0.25  # the smallest patch a multicopter's feet could stand on


def check_zone(corners_map: np.ndarray, index: int) -> None:
    """Refuse a zone that is not a simple polygon of some area: a self-intersecting one
    (corners given out of order) has no inside to fit a plane to, yet its triangles would
    still collect points and could be judged flat."""
    corners = np.asarray(corners_map, float)[:, :2]
    zone = shapely.Polygon(corners)
    if not zone.is_valid:
        raise InputError(
            f"landing zone {index}: its corners cross ({shapely.is_valid_reason(zone)}); give them in order"
            " around the zone"
        )
    if zone.area < MIN_ZONE_AREA_M2:
        raise InputError(f"landing zone {index}: area {zone.area:.2f} m2, at least {MIN_ZONE_AREA_M2} m2")


def fit_plane(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(centroid, unit normal with non-negative z) of the least-squares plane (SVD)."""
    centroid = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centroid, full_matrices=False)
    normal = vt[-1]
    return centroid, normal if normal[2] >= 0 else -normal


def vet_zone(xyz: np.ndarray, corners_cloud: np.ndarray, p: LandingParams, index: int = 0) -> ZoneVerdict:
    zone = shapely.Polygon(corners_cloud)
    inside = shapely.contains_xy(zone, xyz[:, 0], xyz[:, 1])
    pts = xyz[inside]
    if len(pts) < p.min_points:
        return ZoneVerdict(
            index,
            corners_cloud,
            len(pts),
            float("nan"),
            float("nan"),
            0,
            False,
            f"only {len(pts)} scan points in the zone (need {p.min_points})",
        )
    # robust: fit on the lower bulk (the roof), not on what stands on it
    z_ref = np.percentile(pts[:, 2], 25)
    base = pts[np.abs(pts[:, 2] - z_ref) < max(p.obstacle_height_m, 0.05) * 2]
    centroid, normal = fit_plane(base if len(base) >= p.min_points else pts)
    for _ in range(2):
        dist = (pts - centroid) @ normal
        inl = np.abs(dist) < p.obstacle_height_m
        if inl.sum() < p.min_points:
            break
        centroid, normal = fit_plane(pts[inl])
    dist = (pts - centroid) @ normal
    inl = np.abs(dist) < p.obstacle_height_m
    roughness_mm = float(np.sqrt(np.mean(dist[inl] ** 2)) * 1000) if inl.any() else float("inf")
    inclination = float(np.degrees(np.arccos(np.clip(abs(normal[2]), 0, 1))))
    obstacles = int((dist > p.obstacle_height_m).sum())
    reasons = []
    if inclination >= p.inclination_max_deg:
        reasons.append(f"inclination {inclination:.1f} deg >= {p.inclination_max_deg:g}")
    if roughness_mm >= p.roughness_max_mm:
        reasons.append(f"roughness {roughness_mm:.0f} mm >= {p.roughness_max_mm:g}")
    if obstacles:
        reasons.append(f"{obstacles} points stand more than {p.obstacle_height_m:g} m above the plane")
    return ZoneVerdict(
        index,
        corners_cloud,
        len(pts),
        inclination,
        roughness_mm,
        obstacles,
        not reasons,
        "; ".join(reasons) or "flat and smooth",
        float(np.median(pts[:, 2])),
    )


def rank_zones(verdicts: list[ZoneVerdict]) -> list[ZoneVerdict]:
    """Feasible first, then the smoothest and flattest."""
    return sorted(
        verdicts,
        key=lambda v: (
            not v.feasible,
            np.nan_to_num(v.roughness_mm, nan=1e9),
            np.nan_to_num(v.inclination_deg, nan=1e9),
        ),
    )
