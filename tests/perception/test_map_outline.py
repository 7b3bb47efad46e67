"""The map's side of the match, built on the worker thread beside the scan's outline."""

from __future__ import annotations

import numpy as np
import pytest

import perception.map_outline as map_outline
from gcs.sim.lidar import Drift, simulate_scan
from perception.contour import roof_boundaries
from perception.edges import from_segments
from perception.filters import altitude_mask, filter_roofs
from perception.height_grid import HeightGrid
from perception.map_outline import build, needed_half_m
from perception.matching import match_fast
from perception.params import FilterParams
from perception.pipeline import LandingCheckParams, localize
from perception.scan_geometry import ScanGeometry
from planning.timing import StageTimer
from tests.perception.test_matching import CITY

PARAMS = LandingCheckParams(filters=FilterParams(altitude_min_m=5, altitude_max_m=20))


@pytest.fixture(scope="module")
def scan():
    return simulate_scan(CITY, (1.0, -1.0, 24.0), Drift(17.0, -23.0, 141.0), seed=3)


def test_the_band_bounds_the_outline_the_window_must_hold(scan):
    """The window is sized from the points in the altitude band before any filtering; the
    outline drawn afterwards must never reach farther (with and without the sensor)."""
    xyz = scan.xyz_vehicle
    f = filter_roofs(xyz, PARAMS.filters)
    geometry = ScanGeometry.of(scan.geometry)
    edges = roof_boundaries(
        xyz[f.keep], f.cluster[f.keep], PARAMS.contour, geometry, grid=HeightGrid(xyz, 0.5)
    )
    band = xyz[altitude_mask(xyz, PARAMS.filters), :2]
    for reference in (geometry.xy, xyz[:, :2].mean(axis=0)):
        need = needed_half_m(10.0, edges.reshape(-1, 2), reference)
        assert need <= needed_half_m(10.0, band, reference)


def test_a_ready_made_lookup_matches_as_one_built_in_line(scan):
    xyz = scan.xyz_vehicle
    loc = localize(xyz, CITY, (4.0, 2.0), scan.geometry, PARAMS)
    assert loc.match.accepted, loc.match.reason
    ready = build(CITY, (4.0, 2.0), 45.0, (5.0, 20.0), 0.0, PARAMS.match)
    outline = from_segments(loc.edges_cloud, 0.1)
    reference = ScanGeometry.of(scan.geometry).xy
    grid = HeightGrid(xyz, 0.5)
    inline = match_fast(outline, ready.edges, (4.0, 2.0), 10.0, reference, PARAMS.match, grid)
    given = match_fast(outline, ready.edges, (4.0, 2.0), 10.0, reference, PARAMS.match, grid, ready.lookup)
    assert (inline.x_m, inline.y_m, inline.yaw_deg, inline.accepted) == (
        given.x_m,
        given.y_m,
        given.yaw_deg,
        given.accepted,
    )


def test_the_check_reports_the_map_side_beside_its_stages(scan):
    timer = StageTimer()
    loc = localize(scan.xyz_vehicle, CITY, (4.0, 2.0), scan.geometry, PARAMS, timer)
    t = timer.as_dict()
    assert loc.match.accepted
    assert t["map_outline"] > 0
    stages = sum(v for k, v in t.items() if k not in ("total", "map_outline"))
    assert t["total"] == pytest.approx(stages)  # the wall time: the worker's is not added


def test_a_failure_on_the_worker_reaches_the_caller(scan, monkeypatch):
    def broken(*_args, **_kwargs):
        raise RuntimeError("map raster failed")

    monkeypatch.setattr(map_outline, "from_map", broken)
    with pytest.raises(RuntimeError, match="map raster failed"):
        localize(scan.xyz_vehicle, CITY, (4.0, 2.0), scan.geometry, PARAMS)


def test_a_scan_with_no_roof_drops_the_map_side_and_says_so():
    rng = np.random.default_rng(0)
    ground = np.column_stack([rng.uniform(-20, 20, (3000, 2)), rng.normal(6.0, 0.02, 3000)])
    ground[:, 2] += rng.uniform(0, 5, 3000)  # in the band, but no roof: rough
    loc = localize(ground, CITY, (4.0, 2.0), None, PARAMS)
    assert loc.match is None and "no roof outline" in loc.reason
