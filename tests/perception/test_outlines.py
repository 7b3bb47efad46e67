"""Oriented outlines on both sides of the match, and which scan edges are real roof edges."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

from gcs.sim.lidar import Drift, simulate_scan
from perception.contour import alpha_boundary, roof_boundaries
from perception.edges import from_map, from_segments
from perception.filters import filter_roofs
from perception.height_grid import HeightGrid
from perception.params import FilterParams
from perception.scan_geometry import ScanGeometry
from tests.perception.test_foundations import dense_rectangle
from tests.planning.synthetic import box_building, city_of


@given(st.floats(4, 25), st.floats(4, 25), st.floats(0, 90))
def test_alpha_outline_normals_point_out_of_the_roof(w, h, yaw):
    rect, pts = dense_rectangle(w, h, yaw)
    samples = from_segments(alpha_boundary(pts, 2.0), 0.1)
    outside = samples.xy_m + 0.3 * samples.normal
    inside = samples.xy_m - 0.3 * samples.normal
    # a rotated grid sample outlines a staircase: its risers' normals are off by up to 45 deg
    assert shapely.contains_xy(rect, outside[:, 0], outside[:, 1]).mean() < 0.05
    assert shapely.contains_xy(rect, inside[:, 0], inside[:, 1]).mean() > 0.95
    assert samples.total_m == pytest.approx(
        np.linalg.norm(np.diff(alpha_boundary(pts, 2.0), axis=1), axis=2).sum()
    )


def test_map_edges_join_equal_roofs_and_face_both_ways_at_a_step():
    # three blocks in a row: 0 and 1 share a wall at one height, 2 is 4 m taller than 1
    city = city_of(
        [
            box_building(0, 0, 0, 10, 10, 10.0),
            box_building(1, 10, 0, 10, 10, 10.0),
            box_building(2, 20, 0, 10, 10, 14.0),
        ]
    )
    e = from_map(city, (-10, -10, 30, 10), 0.1, (5, 20))

    def wall_at(edges, x):  # samples on the north-south wall at x, facing east or west
        return (np.abs(edges.xy_m[:, 0] - x) < 0.11) & (np.abs(edges.normal[:, 0]) > 0.5)

    assert not wall_at(e, 5.0).any()  # the shared wall of two equal roofs is no edge
    at_step = wall_at(e, 15.0) & (np.abs(e.xy_m[:, 1]) < 4)
    assert at_step.sum() > 60
    facing = np.sign(e.normal[at_step, 0])
    assert (facing > 0).any() and (facing < 0).any()  # the low roof's edge faces east, the high one's west
    # the low roof's samples at the step are marked: the coarse correlation leaves them out,
    # or the two faces, a tenth of a metre apart, would cancel in it
    assert e.below_step[at_step][facing > 0].all() and not e.below_step[at_step][facing < 0].any()
    assert not e.below_step[~at_step & ~wall_at(e, 15.0)].any()
    total = from_map(city, (-10, -10, 30, 10), 0.1, (5, 12))  # 14 m is outside the band: no roof there
    assert not (wall_at(total, 15.0) & (total.normal[:, 0] < 0)).any()
    assert (wall_at(total, 15.0) & (total.normal[:, 0] > 0)).sum() > 60
    # every normal points from a roof to lower ground (or to a roof out of the band)
    assert np.allclose(np.linalg.norm(e.normal, axis=1), 1.0)


def test_map_normals_at_a_diagonal_step_stay_square_to_it():
    # two blocks at 30 degrees sharing a wall, 10 m and 14 m high: each roof's samples on
    # the shared wall face the other roof; smoothed together, the two sides had cancelled
    # to noise (the Helsinki scan that saw "no step" at 84 % of the map's edges it saw)
    yaw = 30.0
    u = np.array([np.cos(np.radians(yaw)), np.sin(np.radians(yaw))])  # from block 0 to block 1
    c1 = 10 * u
    city = city_of(
        [
            box_building(0, 0, 0, 10, 10, 10.0, yaw_deg=yaw),
            box_building(1, c1[0], c1[1], 10, 10, 14.0, yaw_deg=yaw),
        ]
    )
    e = from_map(city, (-12, -12, 22, 18), 0.1, (5, 20))
    along = (e.xy_m - 5 * u) @ np.array([-u[1], u[0]])
    on_wall = (np.abs((e.xy_m - 5 * u) @ u) < 0.15) & (np.abs(along) < 4)
    assert on_wall.sum() > 80
    cos = e.normal[on_wall] @ u
    off_deg = np.degrees(np.arccos(np.clip(np.abs(cos), 0, 1)))
    # a 0.1 m staircase smoothed over 0.2 m: within 9 degrees (mixed, it was 30 at the median)
    assert np.median(off_deg) < 4 and off_deg.max() < 12
    assert (cos > 0).sum() > 30 and (cos < 0).sum() > 30  # the low roof faces the high, and back


def test_field_of_regard_is_the_tilting_fan():
    g = ScanGeometry((0.0, 0.0, 20.0), yaw_deg=90.0, tilt_max_deg=40.0, range_max_m=30.0)
    # heading north: along-track is y; the fan spans x
    pts = np.array([[0, 10, 5], [0, 13.5, 5], [15, 0, 5], [0, 0, 25], [0, 30, 0]], float)
    assert g.covers(pts).tolist() == [True, False, True, False, False]
    assert ScanGeometry.of((1, 2, 3)).yaw_deg is None and ScanGeometry.of(None) is None


def test_coverage_edges_are_dropped_and_roof_edges_kept():
    """A roof larger than the scan: the outline of what the LiDAR reached is not a roof edge."""
    city = city_of([box_building(0, 0, 0, 80, 16, 10.0)])  # 80 m long, 16 m wide
    drift = Drift(3.0, -7.0, 20.0)
    scan = simulate_scan(city, (0.0, 6.0, 25.0), drift, seed=1, clutter=False)
    f = filter_roofs(scan.xyz_vehicle, FilterParams(altitude_min_m=5, altitude_max_m=20))
    roof = scan.xyz_vehicle[f.keep]
    raw = roof_boundaries(roof, f.cluster[f.keep])
    kept = roof_boundaries(roof, f.cluster[f.keep], geometry=scan.geometry, scan_xyz=scan.xyz_vehicle)
    footprint = city.footprints[0].exterior
    mid = drift.to_map(np.column_stack([kept.mean(axis=1), np.zeros(len(kept))]))[:, :2]
    on_roof_edge = shapely.distance(footprint, shapely.points(mid)) < 0.5
    assert on_roof_edge.mean() > 0.9
    mid_raw = drift.to_map(np.column_stack([raw.mean(axis=1), np.zeros(len(raw))]))[:, :2]
    assert (shapely.distance(footprint, shapely.points(mid_raw)) >= 0.5).sum() > 20  # there were some


def test_a_taller_neighbours_shadow_on_a_roof_is_not_its_edge():
    """Over an 18 m roof, looking north across its edge at a 10 m roof beyond: the tall
    block hides the low roof's first 3.7 m, so the low roof's outline there is a shadow's
    edge, not the roof's; the tall roof's own edge, the occluder, is exact."""
    city = city_of([box_building(0, 0, 0, 24, 10, 18.0), box_building(1, 0, 10, 24, 10, 10.0)])
    drift = Drift(0.0, 0.0, 0.0)
    scan = simulate_scan(city, (0.0, -2.0, 33.0), drift, seed=2, clutter=False, heading_deg=0.0)
    xyz = scan.xyz_vehicle
    f = filter_roofs(xyz, FilterParams(altitude_min_m=5, altitude_max_m=30))
    edges = roof_boundaries(xyz[f.keep], f.cluster[f.keep], geometry=scan.geometry, scan_xyz=xyz)
    mid = edges.mean(axis=1)
    d = edges[:, 1] - edges[:, 0]
    # the roof is on an edge's left: running east, it faces south
    facing_south = d[:, 0] > 0.5 * np.linalg.norm(d, axis=1)
    facing_north = d[:, 0] < -0.5 * np.linalg.norm(d, axis=1)
    # no low-roof edge along the shadow's line, 8.7 m north (the low roof is seen from y = 8.7)
    assert not (facing_south & (mid[:, 1] > 6) & (mid[:, 1] < 11) & (np.abs(mid[:, 0]) < 10)).any()
    tall_north = facing_north & (np.abs(mid[:, 1] - 5.0) < 0.5) & (np.abs(mid[:, 0]) < 10)
    assert np.linalg.norm(d[tall_north], axis=1).sum() > 15  # the tall roof's north edge stays


def test_height_grid_reads_lowest_and_highest():
    xyz = np.array([[0.1, 0.1, 5.0], [0.2, 0.3, 7.0], [3.0, 3.0, 1.0]])
    g = HeightGrid(xyz, 0.5)
    lo, hi = g.at(np.array([[0.4, 0.4], [3.1, 3.2], [1.5, 1.5], [-9.0, 0.0]]))
    assert lo.tolist()[:2] == [5.0, 1.0] and hi.tolist()[:2] == [7.0, 1.0]
    assert np.isinf(lo[2:]).all() and np.isinf(hi[2:]).all()
