"""Coverage missions keep out of the exclusion circles their own fence holds."""

from __future__ import annotations

import numpy as np
import pytest

from missions import items as mi
from missions.builders import coverage_missions
from missions.hazard_fence import closest_approach_m, flown_legs, hazard_circles
from missions.items import Mission
from planning.coverage.params import CoverageParams
from planning.coverage.planner import plan_coverage
from planning.coverage.scenario import load_scenario
from planning.errors import NoSolutionError
from planning.geo import LocalFrame
from tests.conftest import DATA

FRAME = LocalFrame(1.2841, 103.8515)


def _square_loop(half_m: float) -> Mission:
    """Takeoff at home (0, 0), a square loop of waypoints round it, DO_JUMP back, RTL."""
    corners = [(-half_m, -half_m), (half_m, -half_m), (half_m, half_m), (-half_m, half_m)]
    geo = [FRAME.to_geodetic(np.array([[x, y, 30.0]]))[0] for x, y in corners]
    items = [mi.takeoff(FRAME.origin_lat_deg, FRAME.origin_lon_deg, 30.0)]
    items += [mi.waypoint(lat, lon, 30.0) for lat, lon, _ in geo]
    items += [mi.do_jump(1, -1), mi.return_to_launch()]
    return Mission(tuple(items), home=(FRAME.origin_lat_deg, FRAME.origin_lon_deg, 0.0))


def test_the_legs_flown_include_the_climb_out_and_the_jump_back():
    legs = flown_legs(_square_loop(50.0), FRAME)
    # home->takeoff (same point), ->4 corners, corner 4 -> corner 1 by the DO_JUMP
    assert len(legs) == 6
    assert np.allclose(legs[-1, 1], [-50, -50], atol=0.01) and np.allclose(legs[-1, 0], [-50, 50], atol=0.01)
    # the closing leg x = -50 is the nearest to a hazard at (-60, 0)
    assert closest_approach_m(legs, (-60.0, 0.0)) == pytest.approx(10.0, abs=0.01)


def test_circles_are_sized_to_what_the_legs_keep_and_a_hazard_flown_over_gets_none():
    m = _square_loop(50.0)
    hazards = [(-80.0, 0.0, 0.0), (50.0, 0.0, 20.0)]  # 30 m beyond one side; on another
    circles, notes = hazard_circles([m], hazards, FRAME, keep_out_m=0.0)
    assert [round(c.radius_m, 1) for c in circles] == [27.0]  # 30 m less the 3 m margin
    assert "the loops pass 0.0 m from it" in notes[1] and "none is written" in notes[1]
    with pytest.raises(
        NoSolutionError, match=r"UAV 1's mission passes 30.0 m from the hazard at \(-80, 0, 0\)"
    ):
        hazard_circles([m], hazards[:1], FRAME, keep_out_m=40.0)
    circles, _ = hazard_circles([m], hazards[:1], FRAME, keep_out_m=25.0)
    assert circles[0].radius_m == 25.0


@pytest.mark.parametrize(
    ("scenario", "keep_out_m"), [("thesis_20m", 0.0), ("thesis_20m", 10.0), ("thesis_4m_hazard", 10.0)]
)
def test_planned_missions_keep_out_of_every_circle_of_their_fence(scenario, keep_out_m):
    sc = load_scenario(DATA / "scenarios" / f"{scenario}.toml")
    params = CoverageParams(hazard_keep_out_m=keep_out_m)
    plan = plan_coverage(sc.city, sc.area, sc.interval_m, 1, params)
    hazards = np.array([h.position_m for h in sc.city.hazards])
    if keep_out_m:
        for u in plan.uavs:  # the loop itself keeps the keep-out and its margin
            gap = np.linalg.norm(u.loop.samples_m[:, None, :2] - hazards[None, :, :2], axis=-1).min()
            assert gap >= keep_out_m + 3.0 - 1e-6 and u.loop.check.ok
    built = coverage_missions(plan, sc.city.frame, sc.area, hazards, 10.0, keep_out_m=keep_out_m)
    for per_uav in built.per_uav:
        legs = flown_legs(per_uav["mission"], sc.city.frame)
        circles = [
            it for it in per_uav["fence"].items if it.command == mi.mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION
        ]
        assert len(circles) + sum("none is written" in n for n in built.fence_notes) == len(hazards)
        for c in circles:
            centre = sc.city.frame.to_local(c.lat_deg, c.lon_deg, 0.0)[:2]
            assert closest_approach_m(legs, centre) >= c.param1  # param1: the circle's radius
            if keep_out_m:
                assert c.param1 == keep_out_m
