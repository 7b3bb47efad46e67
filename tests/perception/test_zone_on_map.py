"""A zone is refused where the map and the scan disagree about a roof there: a building the
map lacks (added since the survey), or a map's roof the scan does not show (taken down)."""

from __future__ import annotations

import shapely

from gcs.sim.lidar import Drift, simulate_scan
from perception.params import FilterParams
from perception.pipeline import LandingCheckParams, check_landing
from perception.zone_on_map import map_disagreement
from planning.city.model import City
from tests.perception.test_matching import CITY
from tests.perception.test_pipeline import _zone

HOVER, DRIFT = (1.0, -1.0, 24.0), Drift(17.0, -23.0, 141.0)
PARAMS = LandingCheckParams(filters=FilterParams(altitude_min_m=5, altitude_max_m=20))


def _check(city: City):
    scan = simulate_scan(CITY, HOVER, DRIFT, seed=2, clutter=False)  # the world has every building
    return check_landing(scan.xyz_vehicle, city, [_zone(0.5, 0.5)], (4.0, 2.0), scan.geometry, PARAMS)


def test_a_roof_the_map_lacks_is_refused_even_where_the_match_holds():
    assert _check(CITY).land  # the zone on building 0's flat roof
    without = City(tuple(b for b in CITY.buildings if b.id != CITY.buildings[0].id), CITY.frame)
    report = _check(without)
    assert report.match.accepted, report.reason  # the other four still pin the pose
    assert not report.land and "where the map has no building" in report.zones[0].reason


def test_the_rule_both_ways():
    zone = _zone(0.5, 0.5)
    empty = City((), CITY.frame)
    assert map_disagreement(empty, zone, 10.0, 0.0, 5.0).startswith("the scan shows a roof 10.0 m")
    assert map_disagreement(empty, zone, 0.3, 0.0, 5.0) is None  # ground where the map has none
    assert "not in the scan" in map_disagreement(CITY, zone, 0.4, 0.0, 5.0)
    assert map_disagreement(CITY, zone, 10.0, 0.0, 5.0) is None
    assert map_disagreement(CITY, zone, float("nan"), 0.0, 5.0) is None
    assert shapely.Polygon(zone).within(CITY.buildings[0].footprint)
