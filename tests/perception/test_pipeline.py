"""End to end on a simulated scan: the zone is found in the drifted scan and vetted."""

from __future__ import annotations

import numpy as np

from gcs.sim.lidar import Drift, simulate_scan
from perception.landing import LandingParams, fit_plane, vet_zone
from perception.params import FilterParams
from perception.pipeline import LandingCheckParams, check_landing
from tests.perception.test_matching import CITY


def _zone(cx, cy, half=1.0):
    return np.array(
        [[cx - half, cy - half], [cx + half, cy - half], [cx + half, cy + half], [cx - half, cy + half]]
    )


def test_check_landing_finds_the_zone_and_says_land():
    hover = (1.0, -1.0, 24.0)
    drift = Drift(17.0, -23.0, 141.0)
    scan = simulate_scan(CITY, hover, drift, seed=2, clutter=False)
    params = LandingCheckParams(filters=FilterParams(altitude_min_m=5, altitude_max_m=20))
    zones = [_zone(20.0, 30.0), _zone(0.5, 0.5)]  # the first is off every roof
    report = check_landing(
        scan.xyz_vehicle,
        CITY,
        zones,
        prior_map_xy=(4.0, 2.0),
        sensor=scan.geometry,
        params=params,
    )
    assert report.match.accepted and report.land, report.reason
    assert report.best_zone == 1
    z = report.zones[1]
    assert z.feasible and z.inclination_deg < 2 and z.roughness_mm < 20 and z.points > 30
    assert not report.zones[0].feasible
    # the zone found in the scan is where the truth puts it
    truth = drift.to_vehicle(np.column_stack([zones[1], np.zeros(4)]))[:, :2]
    assert np.abs(z.corners_cloud - truth).max() < 0.5
    assert {"filtering", "contour_extraction", "rasterization", "matching", "zone_evaluation"} <= set(
        report.timing_s
    )


def test_vetting_says_no_to_steep_rough_and_cluttered_zones():
    rng = np.random.default_rng(0)
    xy = rng.uniform(0, 4, (800, 2))
    flat = np.column_stack([xy, 10 + rng.normal(0, 0.005, 800)])
    steep = np.column_stack([xy, 10 + np.tan(np.radians(35)) * xy[:, 0]])
    rough = np.column_stack([xy, 10 + rng.normal(0, 0.05, 800)])
    box = np.column_stack([rng.uniform(1.5, 2.5, (80, 2)), 10.6 + rng.uniform(0, 0.3, 80)])
    zone = _zone(2, 2, 1.8)
    p = LandingParams()
    assert vet_zone(flat, zone, p).feasible
    v = vet_zone(steep, zone, p)
    assert not v.feasible and abs(v.inclination_deg - 35) < 1
    assert not vet_zone(rough, zone, p).feasible
    v = vet_zone(np.concatenate([flat, box]), zone, p)
    assert not v.feasible and v.obstacle_points > 0 and v.inclination_deg < 1
    assert "only" in vet_zone(flat[:10], zone, p).reason


def test_plane_fit_property():
    rng = np.random.default_rng(1)
    for _ in range(20):
        n = rng.normal(size=3)
        n[2] = abs(n[2]) + 0.5
        n /= np.linalg.norm(n)
        u = np.cross(n, [1, 0, 0])
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        pts = rng.uniform(-5, 5, (200, 1)) * u + rng.uniform(-5, 5, (200, 1)) * v + [3, 4, 5]
        _, normal = fit_plane(pts)
        assert abs(abs(normal @ n) - 1) < 1e-9


def test_a_zone_whose_corners_cross_or_that_has_no_area_is_refused_before_the_scan_is_read():
    import pytest

    from planning.errors import InputError

    bowtie = np.array([[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]])  # corners out of order
    sliver = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 0.1], [0.0, 0.1]])
    xyz = np.zeros((10, 3))
    with pytest.raises(InputError, match="landing zone 1: its corners cross"):
        check_landing(xyz, CITY, [_zone(0.5, 0.5), bowtie], prior_map_xy=(0.0, 0.0))
    with pytest.raises(InputError, match=r"landing zone 0: area 0.20 m2, at least 0.25 m2"):
        check_landing(xyz, CITY, [sliver], prior_map_xy=(0.0, 0.0))
