"""The landing check (thesis ch. 4, table 4.2's stages): scan + offline map + preselected
zones + a prior position -> where the scan sits in the map, and whether a zone is safe.

``check_landing`` is what the procedure, the CLI and the TUI call. The verdict is
"land" only when the match is accepted (both eq. 4-7 criteria) and the best zone passed
slope, roughness and obstacle checks; every number and the time of every stage come
with it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from perception.contour import rasterize_edges, roof_boundaries
from perception.filters import filter_roofs
from perception.landing import LandingParams, ZoneVerdict, map_to_cloud, rank_zones, vet_zone
from perception.matching import MatchParams, MatchResult, match_fast
from perception.params import ContourParams, FilterParams
from planning.city.model import City
from planning.city.raster import map_contours
from planning.errors import InputError
from planning.timing import StageTimer

MIN_OUTLINE_EDGES = 20


@dataclass(frozen=True)
class LandingCheckParams:
    filters: FilterParams = field(default_factory=FilterParams)
    contour: ContourParams = field(default_factory=ContourParams)
    match: MatchParams = field(default_factory=MatchParams)
    landing: LandingParams = field(default_factory=LandingParams)
    search_radius_m: float = 10.0
    lidar_range_m: float = 30.0


@dataclass(frozen=True)
class LandingReport:
    match: MatchResult | None
    zones: list[ZoneVerdict]
    best_zone: int | None
    land: bool
    reason: str
    timing_s: dict[str, float]
    counts: dict[str, int]
    edges_cloud: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 2, 2)))

    def as_dict(self) -> dict:
        return {
            "land": self.land,
            "reason": self.reason,
            "match": self.match.as_dict() if self.match else None,
            "zones": [z.as_dict() for z in self.zones],
            "best_zone": self.best_zone,
            "counts": self.counts,
            "timing_s": {k: round(v, 5) for k, v in self.timing_s.items()},
        }


def check_landing(
    xyz: np.ndarray,
    city: City,
    zones_map: list[np.ndarray],
    prior_map_xy,
    sensor_xyz=None,
    params: LandingCheckParams = LandingCheckParams(),
) -> LandingReport:
    """Localize the scan ``xyz`` (vehicle frame) in ``city`` near ``prior_map_xy``; vet the zones."""
    if not zones_map:
        raise InputError("give at least one landing zone (4 corners in map coordinates)")
    timer = StageTimer()
    with timer.stage("filtering"):
        f = filter_roofs(xyz, params.filters)
    counts = dict(f.counts)
    with timer.stage("contour_extraction"):
        edges = roof_boundaries(
            xyz[f.keep],
            f.cluster[f.keep],
            params.contour,
            sensor_xyz,
            params.lidar_range_m if sensor_xyz is not None else None,
        )
    counts["boundary_edges"] = len(edges)
    if len(edges) < MIN_OUTLINE_EDGES:
        return LandingReport(
            None,
            [],
            None,
            False,
            "no roof outline in the scan to match against the map",
            timer.as_dict(),
            counts,
            edges,
        )
    with timer.stage("rasterization"):
        img, frame = rasterize_edges(edges, params.contour.resolution_m)
        prior = np.asarray(prior_map_xy, float)
        r = params.search_radius_m + 0.75 * max(img.shape) * params.contour.resolution_m
        map_img, map_frame = map_contours(
            city, (prior[0] - r, prior[1] - r, prior[0] + r, prior[1] + r), params.contour.resolution_m
        )
    with timer.stage("matching"):
        match = match_fast(img, frame, map_img, map_frame, params.match)
    with timer.stage("zone_evaluation"):
        verdicts = [
            vet_zone(
                xyz,
                map_to_cloud(np.asarray(z, float)[:, :2], match.x_m, match.y_m, match.yaw_deg),
                params.landing,
                i,
            )
            for i, z in enumerate(zones_map)
        ]
        ranked = rank_zones(verdicts)
    best = ranked[0]
    if not match.accepted:
        land, reason = (
            False,
            (
                f"match rejected: r_pa {match.r_pa:.0%} (need {params.match.r_pa_min:.0%}), "
                f"r_fspd {match.r_fspd:.0%} (need {params.match.r_fspd_min:.0%})"
            ),
        )
    elif not best.feasible:
        land, reason = False, f"no feasible zone: {best.reason}"
    else:
        land, reason = True, f"zone {best.index}: {best.reason}"
    return LandingReport(
        match, verdicts, best.index if match.accepted else None, land, reason, timer.as_dict(), counts, edges
    )
