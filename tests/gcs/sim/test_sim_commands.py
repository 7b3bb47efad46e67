"""The simulator's commands behave as the autopilots' do, and it refuses to fly through
buildings: a bad plan ends in a reported crash, never in a silent pass."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from gcs.commands import CommandError
from gcs.conventions import Autopilot
from gcs.sim.config import SimConfig
from gcs.sim.in_process import start_simulated
from tests.gcs.sim.conftest import wait_until


def nearest_building(city, xy, min_area_m2=300.0):
    near = city.tree.query(shapely.Point(*xy).buffer(120), predicate="intersects")
    near = [i for i in near if city.footprints[i].area > min_area_m2]
    return min(near, key=lambda i: city.footprints[i].distance(shapely.Point(*xy)))


def test_ardupilot_copter_refusals_in_words(singapore):
    with start_simulated(singapore, SimConfig(speedup=10)) as s:
        v = s.vehicle
        with pytest.raises(CommandError, match="FAILED"):
            v.takeoff(10)  # not armed
        with pytest.raises(CommandError, match="FAILED"):
            v.set_mode("AUTO")  # no mission
        v.set_mode("LAND")
        with pytest.raises(CommandError, match="FAILED"):
            v.arm()  # LAND is not an armable mode on ArduCopter
        v.set_mode("GUIDED")
        wait_until(lambda: v.state.mode == "GUIDED", 3, "GUIDED in the heartbeat")
        v.arm()
        v.takeoff(15)
        wait_until(lambda: v.state.landed_state == "IN_AIR", 10, "in the air")
        with pytest.raises(CommandError, match="FAILED"):
            v.disarm()  # flying: only a forced disarm
        wait_until(lambda: any("flying" in t for t in v.state.status_texts), 2, "the refusal text")
        texts = " | ".join(v.state.status_texts)
        assert "Mode not armable" in texts and "no mission" in texts


def test_flying_into_a_building_is_a_crash(singapore):
    with start_simulated(singapore, SimConfig(speedup=20)) as s:
        v, sim = s.vehicle, s.sim
        home = sim.estimate.home_m
        i = nearest_building(singapore, home[:2])
        centre = singapore.footprints[i].centroid
        top = float(singapore.top_m[i])
        assert top > 9  # the test needs a building taller than the flight
        v.set_mode("GUIDED")
        v.arm()
        v.takeoff(6)
        wait_until(lambda: sim.kin.position_m[2] > home[2] + 5.5, 20, "the climb")
        aim = sim.estimate.local_from_map([centre.x, centre.y, home[2] + 6])
        v.goto_local(aim[1], aim[0], -aim[2])
        wait_until(lambda: sim.kin.crashed, 40, "the crash")
        assert "hit building" in sim.kin.crashed
        wait_until(lambda: any("Crash" in t for t in v.state.status_texts), 3, "the crash report")
        assert not sim.armed
        wait_until(lambda: not v.state.armed, 3, "the disarmed heartbeat")
        with pytest.raises(CommandError, match="FAILED"):
            v.arm()


def test_land_at_a_local_point_on_a_roof_and_point_the_gimbal(singapore):
    with start_simulated(singapore, SimConfig(speedup=20)) as s:
        v, sim = s.vehicle, s.sim
        home = sim.estimate.home_m
        i = nearest_building(singapore, home[:2])
        roof = singapore.footprints[i]
        top = float(singapore.top_m[i])
        spot = np.array([roof.representative_point().x, roof.representative_point().y, top])
        v.set_mode("GUIDED")
        v.arm()
        v.takeoff(float(top + 15 - home[2]))
        wait_until(lambda: sim.kin.position_m[2] > top + 14, 40, "the climb above the roof")
        local = sim.estimate.local_from_map(spot)
        v.land_local(local[1], local[0])  # ArduPilot: flown over in GUIDED, landed in LAND
        wait_until(lambda: not v.state.armed and sim.kin.on_ground, 80, "landing and disarm")
        assert np.hypot(*(sim.true_position_m[:2] - spot[:2])) < 0.5
        assert abs(sim.true_position_m[2] - top) < 0.05  # on the roof, not the street
        assert sim.kin.crashed is None
        # stare: the ROI points the gimbal down at the target, from the roof
        target = np.array([home[0], home[1], home[2]])
        lat, lon, alt = singapore.frame.to_geodetic(target)
        v.commands.set_roi(float(lat), float(lon), float(alt))
        wait_until(lambda: sim.gimbal.roi_map_m is not None, 2, "the ROI")
        d = target - sim.true_position_m
        want_pitch = math.degrees(math.atan2(d[2], math.hypot(d[0], d[1])))
        wait_until(lambda: abs(sim.gimbal.pitch_deg - want_pitch) < 0.5, 2, "the gimbal on the target")

        def reported_pitch():  # from GIMBAL_DEVICE_ATTITUDE_STATUS's quaternion, as the GCS sees it
            w, x, y, z = v.state.gimbal_quaternion
            return math.degrees(math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x)))))

        wait_until(lambda: abs(reported_pitch() - want_pitch) < 0.5, 3, "the reported gimbal pitch")


def test_px4_conventions_takeoff_hold_reposition_rtl(singapore):
    with start_simulated(singapore, SimConfig(autopilot="px4", speedup=20)) as s:
        v, sim = s.vehicle, s.sim
        wait_until(lambda: v.state.autopilot is Autopilot.PX4, 3, "a PX4 heartbeat")
        v.arm()
        v.takeoff(60)  # PX4: TAKEOFF mode, then it holds (LOITER)
        wait_until(lambda: v.state.mode == "LOITER" and v.state.alt_rel_m > 59, 40, "take-off then hold")
        st = v.state
        lat = st.lat_deg + 30 / 111_320
        v.commands.reposition(lat, st.lon_deg, 60)
        wait_until(lambda: abs(v.state.lat_deg - lat) < 1e-5 and v.state.alt_rel_m > 59, 30, "reposition")
        v.return_to_launch()
        wait_until(lambda: not v.state.armed, 90, "RTL, landing at home and disarm")
        assert np.hypot(*(sim.true_position_m[:2] - sim.estimate.home_m[:2])) < 1.0
        assert sim.kin.crashed is None


def test_arducopter_loiter_sinks_on_an_untouched_throttle_and_brake_holds():
    """What ArduCopter SITL showed: LOITER flies the sticks, and SITL's throttle rests at its
    minimum, so a hovering copter in LOITER came down 11 m in 5 s; BRAKE, the GCS's hold,
    keeps the height."""
    with start_simulated(None, SimConfig(speedup=20)) as s:
        v, sim = s.vehicle, s.sim
        v.set_mode("GUIDED")
        v.arm()
        v.takeoff(20)
        wait_until(lambda: sim.kin.position_m[2] > 19.5, 20, "the climb")
        v.hold()
        wait_until(lambda: v.state.mode == "BRAKE", 3, "BRAKE in the heartbeat")
        z = sim.kin.position_m[2]
        start = sim.sim_time_s
        wait_until(lambda: sim.sim_time_s > start + 5, 5, "5 s of simulated time")
        assert abs(sim.kin.position_m[2] - z) < 0.5
        v.set_mode("LOITER")
        wait_until(lambda: sim.kin.on_ground, 30, "LOITER sinking to the ground")
