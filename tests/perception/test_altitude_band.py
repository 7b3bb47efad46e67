"""The altitude band is measured from the ground the scan shows, so a cloud in another
datum (the Delft strip lifted as if to ellipsoidal heights) is checked the same, and the
report says which band was used."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gcs.sim.lidar import Drift
from perception.params import BandReference, FilterParams
from perception.pipeline import LandingCheckParams, localize
from perception.scan_ground import scan_ground
from planning.geo import ProjectedToLocal, wrap_deg
from tests.perception.test_delft import delft  # noqa: F401  (the fixture)
from tests.perception.test_matching import CITY

ELLIPSOID_OVER_NAP_M = 43.3  # about what ETRS89 heights add to NAP in Delft


def test_the_ground_is_the_low_tail_of_the_cells_minima():
    rng = np.random.default_rng(1)
    ground = np.column_stack([rng.uniform(0, 60, (20_000, 2)), 12.0 + rng.normal(0, 0.03, 20_000)])
    roofs = np.column_stack([rng.uniform(5, 55, (60_000, 2)), 12.0 + rng.uniform(4, 15, 60_000)])
    noise = np.column_stack([rng.uniform(0, 60, (10, 2)), np.full(10, -30.0)])  # returns below ground
    g = scan_ground(np.vstack([ground, roofs, noise]))
    assert g.z_m == pytest.approx(12.0, abs=0.15) and g.share > 0.2
    walled = scan_ground(roofs)  # no ground seen: the lowest roofs are taken for it
    assert walled.z_m > 15.0


def test_a_cloud_in_another_datum_localizes_with_the_defaults(delft):  # noqa: F811
    city, xyz = delft
    rd = ProjectedToLocal("EPSG:28992", frame=city.frame)
    centre = np.asarray(rd.to_local(np.array([85030.0]), np.array([447500.0]), np.array([0.0])))[0, :2]
    patch = xyz[np.hypot(*(xyz[:, :2] - centre).T) < 25]
    drift = Drift(12.0, -20.0, 140.0)
    lifted = drift.to_vehicle(patch) + np.array([0.0, 0.0, ELLIPSOID_OVER_NAP_M])
    prior = centre + np.array([3.0, -4.0])
    loc = localize(lifted, city, prior, None, LandingCheckParams())
    assert loc.band.reference is BandReference.SCAN_GROUND
    assert loc.band.ground_z_m == pytest.approx(ELLIPSOID_OVER_NAP_M, abs=0.6)
    assert loc.band.min_m == pytest.approx(loc.band.ground_z_m + 2.0)
    m = loc.match
    assert m is not None and m.accepted, m and m.reason
    est = m.to_map(drift.to_vehicle(np.array([[*centre, 0.0]]))[:, :2])[0]
    assert np.hypot(*(est - centre)) < 0.5 and abs(wrap_deg(m.yaw_deg - drift.yaw_deg)) < 1.0
    # the same band in the frame finds only the strip's tallest roofs (43 m + 2..20 m)
    framed = LandingCheckParams(filters=replace(FilterParams(), altitude_reference=BandReference.FRAME))
    in_frame = localize(lifted, city, prior, None, framed)
    assert in_frame.band.ground is None
    assert in_frame.counts["after_altitude"] < loc.counts["after_altitude"] / 3
    assert "above the scan's ground at 43." in loc.band.describe()


def test_a_scan_of_one_wide_roof_says_how_to_read_it_in_the_frame():
    rng = np.random.default_rng(2)
    roof = np.column_stack([rng.uniform(0, 40, (30_000, 2)), 15.0 + rng.normal(0, 0.01, 30_000)])
    loc = localize(roof, CITY, (0.0, 0.0), None, LandingCheckParams())
    assert loc.match is None and 'altitude_reference = "frame"' in loc.reason


def test_the_eaves_of_the_delft_strip_are_fitted_from_its_own_lidar(delft):  # noqa: F811
    """No overhang given: the match finds the BGT's wall lines under the roofs' edges by
    about what scripts/measure_overhang.py measured on the block (0.27 m)."""
    city, xyz = delft
    rd = ProjectedToLocal("EPSG:28992", frame=city.frame)
    centre = np.asarray(rd.to_local(np.array([85030.0]), np.array([447500.0]), np.array([0.0])))[0, :2]
    patch = xyz[np.hypot(*(xyz[:, :2] - centre).T) < 25]
    drift = Drift(-8.0, 15.0, 233.0)
    prior = centre + np.array([-2.0, 3.0])
    m = localize(drift.to_vehicle(patch), city, prior, None, LandingCheckParams()).match
    assert m.accepted and m.eaves_applied, m.reason
    assert 0.15 < m.eaves_m < 0.4 and m.eaves_sigma_m < 0.05, (m.eaves_m, m.eaves_sigma_m)
    est = m.to_map(drift.to_vehicle(np.array([[*centre, 0.0]]))[:, :2])[0]
    assert np.hypot(*(est - centre)) < 0.3
