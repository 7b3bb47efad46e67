"""The fast matcher recovers a drifted scan's pose (heading uniform in 0-360 degrees, tens of
metres of drift, a prior 5 m off) in a distinctive synthetic city, and refuses what it
cannot pin down."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.sim.lidar import Drift, simulate_scan
from perception.edges import OrientedEdges, from_map
from perception.matching import match_fast
from perception.params import FilterParams
from perception.pipeline import LandingCheckParams, localize
from planning.geo import rotate_deg, wrap_deg
from tests.planning.synthetic import box_building, city_of

CITY = city_of(
    [
        box_building(0, 0, 0, 18, 11, 10.0, yaw_deg=12),
        box_building(1, 22, 6, 9, 20, 8.0, yaw_deg=-5),
        box_building(2, -6, 19, 14, 7, 12.0, yaw_deg=40),
        box_building(3, 9, -18, 7, 7, 9.0),
        box_building(4, -20, -8, 10, 16, 11.0, yaw_deg=70),
    ]
)
BAND = FilterParams(altitude_min_m=5, altitude_max_m=20)


def _pose_error_at(point_map, drift, m):
    pv = drift.to_vehicle(np.array([point_map]))[0]
    est = m.to_map(pv[:2])[0]
    return float(np.hypot(*(est - np.asarray(point_map[:2])))), abs(wrap_deg(m.yaw_deg - drift.yaw_deg))


@pytest.mark.parametrize("seed", range(4))
def test_recovers_the_drifted_pose(seed):
    rng = np.random.default_rng(seed)
    hover = (rng.uniform(-4, 4), rng.uniform(-4, 4), 24.0)
    drift = Drift(rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(0, 360))
    scan = simulate_scan(CITY, hover, drift, seed=seed)
    prior = np.asarray(hover[:2]) + rng.uniform(-5, 5, 2)
    m = localize(scan.xyz_vehicle, CITY, prior, scan.geometry, LandingCheckParams(filters=BAND)).match
    err_m, err_deg = _pose_error_at(hover, drift, m)
    assert m.accepted, f"rejected ({m.reason}); error {err_m:.2f} m {err_deg:.2f} deg"
    assert err_m < 0.3 and err_deg < 1.0, f"accepted a wrong pose: {err_m:.2f} m, {err_deg:.2f} deg"
    assert abs(m.scale - 1) < 0.02


def _map_outline_as_scan(drift, centre, radius_m, scale=1.0):
    """The map's own outline near ``centre``, carried into a drifted frame and scaled about
    the centre's image there: (scan outline, map outline, centre in the scan's frame)."""
    ref = from_map(CITY, (centre[0] - 40, centre[1] - 40, centre[0] + 40, centre[1] + 40), 0.1, (5, 20))
    near = ref.subset(np.hypot(*(ref.xy_m - np.asarray(centre)).T) < radius_m)
    to_vehicle = drift.to_vehicle
    xy = to_vehicle(np.column_stack([near.xy_m, np.zeros(len(near))]))[:, :2]
    cv = to_vehicle(np.array([[*centre, 0.0]]))[0, :2]
    return (
        OrientedEdges(cv + (xy - cv) * scale, rotate_deg(near.normal, -drift.yaw_deg), near.length_m * scale),
        ref,
        cv,
    )


@pytest.mark.parametrize("scale", [0.92, 1.0, 1.08])
def test_scale_error_is_estimated(scale):
    drift = Drift(12.0, -30.0, 233.0)
    scan, ref, cv = _map_outline_as_scan(drift, (2.0, 1.0), 22.0, scale)
    m = match_fast(scan, ref, (5.0, -3.0), 10.0, cv)
    assert m.accepted, m.reason
    assert abs(m.scale * scale - 1) < 0.01
    err_m, err_deg = _pose_error_at((2.0, 1.0, 0.0), drift, m)
    assert err_m < 0.2 and err_deg < 0.5


def test_one_straight_wall_is_refused():
    """A scan that sees only one straight roof edge could slide along it: not accepted."""
    x = np.arange(-10, 10, 0.1)
    wall = OrientedEdges(
        np.column_stack([x, np.zeros_like(x)]), np.tile([0.0, -1.0], (len(x), 1)), np.full(len(x), 0.1)
    )
    ref = from_map(CITY, (-50, -50, 50, 50), 0.1, (5, 20))
    m = match_fast(wall, ref, (0.0, -6.0), 10.0)
    assert not m.accepted


def test_a_scan_of_somewhere_else_is_refused():
    """The outline of another block (here the map turned 37 degrees and moved 200 m) finds
    no home in this one."""
    elsewhere = city_of([box_building(0, 0, 0, 30, 6, 10.0), box_building(1, 0, 12, 6, 6, 10.0)])
    scan = from_map(elsewhere, (-30, -30, 30, 30), 0.1, (5, 20))
    ref = from_map(CITY, (-60, -60, 60, 60), 0.1, (5, 20))
    m = match_fast(scan, ref, (0.0, 0.0), 10.0, (0.0, 0.0))
    assert not m.accepted, m


def _corner_scan(drift, corner_xy, legs_m, reference_xy, scale):
    """Two walls of one roof meeting at ``corner_xy`` (the roof to the south-west), as a
    scan in a drifted frame whose scale is off by ``scale`` about ``reference_xy``."""
    t = np.arange(0.05, legs_m, 0.1)
    cx, cy = corner_xy
    xy = np.concatenate(
        [np.column_stack([cx - t, np.full_like(t, cy)]), np.column_stack([np.full_like(t, cx), cy - t])]
    )
    normal = np.concatenate([np.tile([0.0, 1.0], (len(t), 1)), np.tile([1.0, 0.0], (len(t), 1))])
    to_vehicle = drift.to_vehicle
    v = to_vehicle(np.column_stack([xy, np.zeros(len(xy))]))[:, :2]
    ref = to_vehicle(np.array([[*reference_xy, 0.0]]))[0, :2]
    return OrientedEdges(
        ref + (v - ref) * scale, rotate_deg(normal, -drift.yaw_deg), np.full(len(xy), 0.1 * scale)
    ), ref


def test_a_corner_pins_the_pose_in_metres_of_wall():
    """A corner of 8 m walls, 3 m from the reference point: held by metres of wall in every
    direction, accepted at the right pose (an eigenvalue limit once refused such corners)."""
    city = city_of([box_building(0, 0, 0, 40, 30, 10.0)])
    ref = from_map(city, (-50, -50, 50, 50), 0.1, (5, 20))
    drift = Drift(-7.0, 11.0, 118.0)
    scan, p0 = _corner_scan(drift, (20.0, 15.0), 8.0, (17.0, 12.0), 1.0)
    m = match_fast(scan, ref, (15.0, 10.0), 10.0, p0)
    assert m.accepted, m.reason
    assert m.support_m > 4.0
    err_m, err_deg = _pose_error_at((17.0, 12.0, 0.0), drift, m)
    assert err_m < 0.1 and err_deg < 0.5


def test_an_unseen_scale_error_that_moves_the_pose_is_refused():
    """A corner 10 m from the reference point cannot tell scale: off by 8 %, the reference
    point is 0.7 m from where a rigid fit puts it, and the scales the vehicle's odometry
    allows (10 %) fit the corner equally well. The match is refused, not accepted 0.7 m off."""
    city = city_of([box_building(0, 0, 0, 40, 30, 10.0)])
    ref = from_map(city, (-50, -50, 50, 50), 0.1, (5, 20))
    drift = Drift(5.0, -9.0, 31.0)
    scan, p0 = _corner_scan(drift, (20.0, 15.0), 10.0, (13.0, 8.0), 1.08)
    m = match_fast(scan, ref, (12.0, 9.0), 10.0, p0)
    assert not m.accepted
    assert "cannot fix scale" in m.reason and m.evidence["scale_spread_m"] > 0.5


@pytest.mark.parametrize("top", [0, 2, 8])
def test_local_headings_are_tried_around_the_best_candidates_only(monkeypatch, top):
    """Each heading candidate is correlated first; then yaw_local_deg around the
    ``yaw_local_top`` of them whose best position peak scores highest, and no others."""
    import perception.matching as matching
    from perception.matching import MatchParams, yaw_candidates

    drift = Drift(12.0, -30.0, 233.0)
    scan, ref, cv = _map_outline_as_scan(drift, (2.0, 1.0), 22.0)
    p = MatchParams(yaw_local_top=top)
    rounds: list[int] = []
    real = matching._MapSpectrum.correlations

    def counted(self, templates):
        rounds.append(len(templates))
        return real(self, templates)

    monkeypatch.setattr(matching._MapSpectrum, "correlations", counted)
    m = match_fast(scan, ref, (5.0, -3.0), 10.0, cv, p)
    candidates = {round(c % 360, 3) for c in yaw_candidates(scan, ref, p)}
    around_all = {round((c + d) % 360, 3) for c in candidates for d in p.yaw_local_deg} - candidates
    assert rounds[0] == len(candidates)  # every candidate fits in this map
    if top == 0:
        assert rounds == [len(candidates)]
    elif top < len(candidates):  # two more headings around each of the best, fewer if shared
        assert 0 < rounds[1] <= 2 * top < len(around_all)
    else:
        assert rounds[1] == len(around_all)
    assert m.accepted, m.reason
    err_m, err_deg = _pose_error_at((2.0, 1.0, 0.0), drift, m)
    assert err_m < 0.2 and err_deg < 0.5
