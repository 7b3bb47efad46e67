"""The eaves fitted in the match: a world whose roofs overhang the map's wall lines by 0,
0.3 or 0.6 m is scanned, matched against the bare footprints with no overhang given, and
the match reports the eaves within its uncertainty and puts the scan where it belongs."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gcs.sim.lidar import Drift, simulate_scan
from perception.matching import MatchParams
from perception.params import BandReference, FilterParams
from perception.pipeline import LandingCheckParams, localize
from planning.city.model import City
from planning.geo import wrap_deg
from tests.perception.test_matching import CITY

PARAMS = LandingCheckParams(
    filters=FilterParams(altitude_min_m=5, altitude_max_m=20, altitude_reference=BandReference.FRAME)
)


def _overhanging(city: City, eaves_m: float) -> City:
    """The world: each roof's outline the footprint pushed out by the eaves (mitred corners)."""
    grown = [replace(b, footprint=b.footprint.buffer(eaves_m, join_style="mitre")) for b in city.buildings]
    return City(tuple(grown), city.frame) if eaves_m else city


@pytest.mark.parametrize("eaves_m", [0.0, 0.3, 0.6])
@pytest.mark.parametrize("seed", [0, 1])
def test_the_eaves_are_fitted_and_taken_out(eaves_m, seed):
    rng = np.random.default_rng(seed)
    hover = np.array([rng.uniform(-4, 4), rng.uniform(-4, 4), 24.0])
    drift = Drift(rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(0, 360))
    scan = simulate_scan(_overhanging(CITY, eaves_m), hover, drift, seed=seed)
    prior = hover[:2] + rng.uniform(-4, 4, 2)
    m = localize(scan.xyz_vehicle, CITY, prior, scan.geometry, PARAMS).match
    assert m.accepted, m.reason
    est = m.to_map(drift.to_vehicle(hover[None])[:, :2])[0]
    assert np.hypot(*(est - hover[:2])) < 0.2 and abs(wrap_deg(m.yaw_deg - drift.yaw_deg)) < 0.5
    assert abs(m.eaves_m - eaves_m) < max(0.08, 3 * m.eaves_sigma_m), (m.eaves_m, m.eaves_sigma_m)
    assert m.eaves_sigma_m < 0.05
    if eaves_m:
        assert m.eaves_applied
        # without the fit, the same scan sits further off (the outline's offset read as scale)
        unfitted = replace(PARAMS, match=MatchParams(fit_eaves=False))
        m0 = localize(scan.xyz_vehicle, CITY, prior, scan.geometry, unfitted).match
        e0 = m0.to_map(drift.to_vehicle(hover[None])[:, :2])[0]
        assert not m0.accepted or np.hypot(*(e0 - hover[:2])) >= np.hypot(*(est - hover[:2])) - 0.02
