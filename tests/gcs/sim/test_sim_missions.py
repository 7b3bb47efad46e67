"""Scripted missions flown by the simulator over lossy memory links, through the GCS's
own ``Vehicle``: a copter (ArduPilot and PX4 conventions) and a plane with a DO_JUMP loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.mock_links import FaultModel
from gcs.sim.config import SimConfig
from gcs.sim.in_process import start_simulated
from missions import items as mi
from missions.items import Mission
from tests.gcs.sim.conftest import wait_until

LOSSY = FaultModel(drop=0.05, delay_s=0.002, jitter_s=0.003, duplicate=0.02, seed=3)


def offset(lat, lon, east_m, north_m):
    return lat + north_m / 111_320.0, lon + east_m / (111_320.0 * math.cos(math.radians(lat)))


@pytest.mark.parametrize("autopilot", ["ardupilot", "px4"])
def test_copter_mission_takeoff_waypoints_land_disarm(singapore, autopilot):
    with start_simulated(singapore, SimConfig(autopilot=autopilot, speedup=20), LOSSY) as s:
        v = s.vehicle
        home = wait_until(lambda: v.state if math.isfinite(v.state.lat_deg) else None, 5, "a position")
        lat, lon = home.lat_deg, home.lon_deg
        # a 40 m triangle at 60 m, above every roof near the open ground the simulator starts on
        wps = [offset(lat, lon, 0, 40), offset(lat, lon, 35, 20)]
        items = [mi.takeoff(lat, lon, 60)] + [mi.waypoint(a, b, 60) for a, b in wps] + [mi.land(lat, lon)]
        assert v.upload(Mission(tuple(items), home=(lat, lon, 0.0))).verified
        if autopilot == "ardupilot":
            v.set_mode("GUIDED")  # ArduCopter does not arm in AUTO
        assert v.state.armed is False
        v.arm()
        v.mission_start()
        wait_until(lambda: v.state.armed and v.state.landed_state == "IN_AIR", 10, "take-off")
        wait_until(lambda: not v.state.armed, 60, "the landing and the automatic disarm")
        v.disarm()  # accepted on the ground: already disarmed
        first = 1 if autopilot == "ardupilot" else 0
        expected = list(range(first, first + len(items)))
        assert s.sim.reached_log == expected
        seen = list(v.state.mission_reached)
        assert seen == sorted(seen) and set(seen) <= set(expected) and len(seen) >= len(expected) - 1
        # HEARTBEAT (armed) and EXTENDED_SYS_STATE (landed) are separate messages on a lossy link
        wait_until(lambda: v.state.landed_state == "ON_GROUND", 5, "the landed state")
        assert s.sim.kin.crashed is None
        # it landed where it took off: the landing item's position, within a metre
        assert np.hypot(*(s.sim.true_position_m[:2] - s.sim.estimate.home_m[:2])) < 1.0
        # and flew the triangle: about 40 + 40 + 40 m plus climb and descent
        assert 200 < s.sim.kin.distance_m < 280


def test_plane_do_jump_loop_then_rtl(singapore):
    cfg = SimConfig(vehicle="plane", speedup=30, autopilot="ardupilot")
    with start_simulated(singapore, cfg, LOSSY) as s:
        v = s.vehicle
        home = wait_until(lambda: v.state if math.isfinite(v.state.lat_deg) else None, 5, "a position")
        lat, lon = home.lat_deg, home.lon_deg
        square = [offset(lat, lon, e, n) for e, n in ((0, 300), (300, 300), (300, 0), (0, 0))]
        items = [mi.takeoff(lat, lon, 120, pitch_deg=12)]
        items += [mi.waypoint(a, b, 120) for a, b in square]
        items += [mi.do_jump(1, 2), mi.return_to_launch()]
        assert v.upload(Mission(tuple(items), home=(lat, lon, 0.0))).verified
        v.set_mode("AUTO")
        v.arm()
        v.mission_start()
        wait_until(lambda: s.sim.mode.name == "RTL", 120, "the loop to end in RTL")
        # ArduPilot numbering: home 0, take-off 1, the square 2..5, DO_JUMP to 2 (sent as 1 + home) twice
        loop = [2, 3, 4, 5]
        assert s.sim.reached_log == [1, *loop, *loop, *loop]
        seen = list(v.state.mission_reached)
        assert set(seen) <= {1, *loop} and len(seen) >= 10
        assert s.sim.kin.crashed is None
        # after RTL the plane circles home at the RTL altitude instead of landing
        wait_until(
            lambda: np.hypot(*(s.sim.true_position_m[:2] - s.sim.estimate.home_m[:2])) < 120,
            60,
            "RTL circling",
        )
        assert not s.sim.kin.on_ground and v.state.armed


def test_plane_lands_from_its_mission_without_crashing(singapore):
    with start_simulated(singapore, SimConfig(vehicle="plane", speedup=30), LOSSY) as s:
        v = s.vehicle
        home = wait_until(lambda: v.state if math.isfinite(v.state.lat_deg) else None, 5, "a position")
        lat, lon = home.lat_deg, home.lon_deg
        legs = [offset(lat, lon, 0, 400), offset(lat, lon, 400, 400), offset(lat, lon, 400, -200)]
        items = [mi.takeoff(lat, lon, 120, pitch_deg=12)]
        items += [mi.waypoint(a, b, alt) for (a, b), alt in zip(legs, (120, 120, 60), strict=True)]
        items += [mi.land(lat, lon)]
        assert v.upload(Mission(tuple(items), home=(lat, lon, 0.0))).verified
        v.set_mode("AUTO")
        v.arm()
        v.mission_start()
        wait_until(
            lambda: s.sim.kin.on_ground and not s.sim.armed and s.sim.kin.distance_m > 500, 90, "the landing"
        )
        assert s.sim.kin.crashed is None and s.sim.reached_log == [1, 2, 3, 4, 5]
        # a glide with no flare: down within a few hundred metres of the spot, stopped
        assert np.hypot(*(s.sim.true_position_m[:2] - s.sim.estimate.home_m[:2])) < 80
        assert s.sim.kin.ground_speed_m_s < 0.05  # disarmed only once it has rolled out
