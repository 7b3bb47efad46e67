"""The landing check (thesis ch. 4, table 4.2's stages): scan + offline map + preselected
zones + a prior position -> where the scan sits in the map, and whether a zone is safe.

``check_landing`` is what the procedure, the CLI and the TUI call. The verdict is
"land" only when the match is accepted (eq. 4-7's criteria and Vantage's own, see
``perception.matching``) and the best zone passed slope, roughness and obstacle checks;
every number and the time of every stage come with it. ``localize`` is the first half
alone (filter, outline, match), for the benchmarks and for a localization without zones.

Departures from the thesis's stages, each measured in ``benchmarks/``: the cloud is
thinned to voxels before normals and clustering; clustering is on a grid, not DBSCAN;
foliage is dropped by planarity; outline edges where the scan (not the roof) ends are
dropped, from the scan's field of regard when the vehicle gives it; and the match uses
oriented outlines (``perception.edges``) instead of moment-aligned contour images.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from perception.altitude_band import AltitudeBand
from perception.contour import rasterize_edges, roof_boundaries
from perception.edges import from_segments
from perception.filters import altitude_mask, filter_roofs
from perception.height_grid import HeightGrid
from perception.landing import LandingParams, ZoneVerdict, check_zone, rank_zones, vet_zone
from perception.map_outline import MapOutlineJob, needed_half_m
from perception.match_result import MatchResult
from perception.matching import MatchParams, match_fast
from perception.matching_thesis import ThesisMatchParams, match_thesis
from perception.params import ContourParams, FilterParams
from perception.scan_geometry import ScanGeometry
from perception.zone_on_map import map_disagreement
from planning.city.model import City
from planning.city.raster import map_contours
from planning.errors import InputError
from planning.param_bounds import Bounded, within
from planning.timing import StageTimer

MIN_OUTLINE_EDGES = 20
# a "ground" under this share of the scan's cells may be one wide roof the scan saw alone
ONE_LEVEL_SHARE = 0.8


@dataclass(frozen=True)
class LandingCheckParams(Bounded):
    filters: FilterParams = field(default_factory=FilterParams)
    contour: ContourParams = field(default_factory=ContourParams)
    match: MatchParams = field(default_factory=MatchParams)
    zone: LandingParams = field(default_factory=LandingParams)
    thesis_match: ThesisMatchParams = field(default_factory=ThesisMatchParams)
    matcher: str = "fast"  # or "thesis", the moment-based baseline
    # how far from the prior the scan may sit: the match window grows with its square
    search_radius_m: float = within(10.0, 0.5, 500.0)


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
    band: AltitudeBand | None = None

    def as_dict(self) -> dict:
        return {
            "land": self.land,
            "reason": self.reason,
            "altitude_band": self.band.as_dict() if self.band else None,
            "match": self.match.as_dict() if self.match else None,
            "zones": [z.as_dict() for z in self.zones],
            "best_zone": self.best_zone,
            "counts": self.counts,
            "timing_s": {k: round(v, 5) for k, v in self.timing_s.items()},
        }


@dataclass(frozen=True)
class Localization:
    match: MatchResult | None  # None when the scan had no roof outline
    edges_cloud: np.ndarray  # (E, 2, 2) the scan's roof outline
    counts: dict[str, int]
    reason: str
    band: AltitudeBand | None = None


def point_spacing_m(xyz: np.ndarray, sample: int = 2_000) -> float:
    """Median distance from a roof point to its nearest neighbour, in plan (scipy k-d tree)."""
    from scipy.spatial import cKDTree

    if len(xyz) < 2:
        return 0.0
    xy = np.asarray(xyz, float)[:, :2]
    probe = xy[:: max(1, len(xy) // sample)]
    # an unbalanced tree builds in half the time and answers the same
    d, _ = cKDTree(xy, balanced_tree=False, compact_nodes=False).query(probe, k=2)
    return float(np.median(d[:, 1]))


def localize(
    xyz: np.ndarray,
    city: City,
    prior_map_xy,
    sensor=None,
    params: LandingCheckParams = LandingCheckParams(),
    timer: StageTimer | None = None,
) -> Localization:
    """Where the scan ``xyz`` (vehicle frame) sits in ``city``, searched near ``prior_map_xy``.

    ``sensor`` is a ``ScanGeometry`` (or just the LiDAR's x, y, z) in the cloud's frame.
    """
    timer = timer or StageTimer()
    geometry = ScanGeometry.of(sensor)
    prior = np.asarray(prior_map_xy, float)[:2]
    # the map's roofs in the band above its ground; the scan's above the ground it shows
    band = (params.filters.altitude_min_m, params.filters.altitude_max_m)
    overhang = params.contour.map_overhang_m
    # the point of the scan that should land near the prior: where the LiDAR was, or the
    # middle of the scan
    reference = geometry.xy if geometry is not None else np.asarray(xyz, float)[:, :2].mean(axis=0)
    job = None
    with timer.stage("filtering"):
        altitude = AltitudeBand.of(xyz, params.filters)
        in_band = altitude_mask(xyz, params.filters, altitude.ground_z_m)
        if params.matcher == "fast" and in_band.any():  # the map's side, beside the scan's
            # the roofs, hence their outline, are among the points in the altitude band
            half = needed_half_m(params.search_radius_m, xyz[in_band, :2], reference)
            job = MapOutlineJob.start(city, prior, half, band, overhang, params.match)
        f = filter_roofs(xyz, params.filters, in_band)
    counts = dict(f.counts)
    with timer.stage("contour_extraction"):
        heights = HeightGrid(xyz, params.contour.probe_cell_m)
        edges = roof_boundaries(xyz[f.keep], f.cluster[f.keep], params.contour, geometry, grid=heights)
    counts["boundary_edges"] = len(edges)
    if len(edges) < MIN_OUTLINE_EDGES:
        if job is not None:
            job.cancel()
        return Localization(None, edges, counts, _no_outline_reason(altitude), altitude)
    res = params.contour.resolution_m
    if params.matcher == "thesis":
        r = needed_half_m(params.search_radius_m, edges.reshape(-1, 2), reference)
        window = (prior[0] - r, prior[1] - r, prior[0] + r, prior[1] + r)
        with timer.stage("rasterization"):
            img, frame = rasterize_edges(edges, res)
            map_img, map_frame = map_contours(city, window, res)
        with timer.stage("matching"):
            match = match_thesis(img, frame, map_img, map_frame, params.thesis_match)
    elif params.matcher == "fast":
        with timer.stage("rasterization"):
            scan_edges = from_segments(edges, res)
            spacing = point_spacing_m(xyz[f.keep])
            counts["point_spacing_mm"] = round(spacing * 1000)
            gap = max(params.contour.thin_cell_m, spacing)
            scan_edges = scan_edges.pushed_out(params.contour.edge_offset_spacing_fraction * gap)
            ready = job.result()
        timer.concurrent("map_outline", ready.seconds)
        counts["map_edge_samples"] = len(ready.edges)
        with timer.stage("matching"):
            match = match_fast(
                scan_edges, ready.edges, prior, params.search_radius_m, reference, params.match, heights,
                ready.lookup,
            )  # fmt: skip
        if np.isfinite(match.eaves_m):  # the map's own push (the prior) and what the fit adds
            match = replace(match, eaves_m=match.eaves_m + overhang)
    else:
        raise InputError(f"unknown matcher {params.matcher!r} (fast or thesis)")
    return Localization(match, edges, counts, match.reason, altitude)


def check_landing(
    xyz: np.ndarray,
    city: City,
    zones_map: list[np.ndarray],
    prior_map_xy,
    sensor=None,
    params: LandingCheckParams = LandingCheckParams(),
) -> LandingReport:
    """Localize the scan ``xyz`` (vehicle frame) in ``city`` near ``prior_map_xy``; vet the zones."""
    if not zones_map:
        raise InputError("give at least one landing zone (4 corners in map coordinates)")
    for i, z in enumerate(zones_map):
        check_zone(z, i)
    timer = StageTimer()
    loc = localize(xyz, city, prior_map_xy, sensor, params, timer)
    match, edges, counts = loc.match, loc.edges_cloud, loc.counts
    if match is None:
        return LandingReport(None, [], None, False, loc.reason, timer.as_dict(), counts, edges, loc.band)
    with timer.stage("zone_evaluation"):
        verdicts = [
            _agreed_with_map(
                vet_zone(xyz, match.to_cloud(np.asarray(z, float)[:, :2]), params.zone, i),
                city, z, loc.band, params.filters,
            )
            for i, z in enumerate(zones_map)
        ]  # fmt: skip
        ranked = rank_zones(verdicts)
    best = ranked[0]
    if not match.accepted:
        land, reason = False, f"match rejected: {match.reason}"
    elif not best.feasible:
        land, reason = False, f"no feasible zone: {best.reason}"
    else:
        land, reason = True, f"zone {best.index}: {best.reason}"
    best_index = best.index if match.accepted else None
    return LandingReport(match, verdicts, best_index, land, reason, timer.as_dict(), counts, edges, loc.band)


def _agreed_with_map(
    verdict: ZoneVerdict, city: City, zone_map, band: AltitudeBand, filters: FilterParams
) -> ZoneVerdict:
    """The verdict, refused where the map and the scan disagree about a roof at the zone
    (``perception.zone_on_map``)."""
    if not verdict.feasible:
        return verdict
    ground = band.ground_z_m  # the frame's zero where the band is in the frame
    why = map_disagreement(city, zone_map, verdict.surface_z_m, ground, filters.altitude_min_m)
    return verdict if why is None else replace(verdict, feasible=False, reason=why)


def _no_outline_reason(band: AltitudeBand) -> str:
    why = "no roof outline in the scan to match against the map"
    if band.ground is not None and band.ground.share > ONE_LEVEL_SHARE:
        why += (
            f" (the band was measured from the scan's lowest surface, {band.ground_z_m:.2f} m, which"
            f" covers {band.ground.share:.0%} of it: if that is a roof, not the ground, set"
            ' [filters] altitude_reference = "frame")'
        )
    return why
