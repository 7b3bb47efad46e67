"""The flight picture's lines and the log's ranking, from telemetry the simulator sends:
GPS fix, satellites, HDOP, EKF flags, speeds, distance from home; STATUSTEXT coloured by
severity and the vehicle's mode changes logged."""

from __future__ import annotations

import asyncio
import math

from gcs.flight_modes import selectable_modes
from gcs.mavlink import mavlink
from gcs.telemetry import VehicleState
from gcs.tui.app import VantageApp
from gcs.tui.flight_picture import distance_m, ekf_text, flight_lines, nav_source_text, target_text
from gcs.tui.modals import ModeScreen
from tests.gcs.tui.test_tui import SIZE, SPEC, simulated_copter, until

GOOD_EKF = (
    mavlink.ESTIMATOR_ATTITUDE
    | mavlink.ESTIMATOR_VELOCITY_HORIZ
    | mavlink.ESTIMATOR_POS_HORIZ_ABS
    | mavlink.ESTIMATOR_POS_VERT_ABS
    | mavlink.ESTIMATOR_POS_HORIZ_REL
)


def test_the_lines_name_what_is_missing_and_what_is_not_known():
    assert ekf_text(GOOD_EKF) == "ok" and ekf_text(-1) == "-"
    assert "no pos" in ekf_text(GOOD_EKF & ~mavlink.ESTIMATOR_POS_HORIZ_ABS)
    assert "GPS glitch" in ekf_text(GOOD_EKF | mavlink.ESTIMATOR_GPS_GLITCH)
    assert abs(distance_m((1.2865, 103.8543), (1.2875, 103.8543)) - 111.2) < 0.5
    assert math.isnan(distance_m(None, (1.0, 2.0)))
    lines = "\n".join(flight_lines(VehicleState(1, gps_fix="NO_FIX", satellites=3)))
    assert "[b red]no fix[/]" in lines and "sats 3" in lines and "hdop -" in lines


def test_the_source_in_use_and_the_target_are_named():
    gps = VehicleState(1, gps_fix="3D_FIX", ekf_flags=GOOD_EKF)
    assert nav_source_text(gps) == "GPS"
    denied = VehicleState(1, gps_fix="NO_FIX", ekf_flags=GOOD_EKF & ~mavlink.ESTIMATOR_POS_HORIZ_ABS)
    assert "relative only" in nav_source_text(denied)
    assert "none" in nav_source_text(VehicleState(1, ekf_flags=mavlink.ESTIMATOR_ATTITUDE))
    assert nav_source_text(VehicleState(1)) == "-"
    guided = VehicleState(1, behaviour="guided", target_distance_m=12.0, target_alt_error_m=-3.0)
    assert target_text(guided) == "12 m (alt -3.0 m)"
    assert target_text(VehicleState(1, behaviour="hold", target_distance_m=12.0)) == "-"


def test_the_mode_list_is_the_firmwares_own():
    copter = mavlink.MAV_TYPE_QUADROTOR
    old = selectable_modes("ardupilot", copter, (4, 0, 7))
    assert "AUTO_RTL" not in old and "AUTOROTATE" not in old and "TURTLE" not in old
    assert {"GUIDED", "BRAKE", "SMART_RTL", "ZIGZAG"} <= set(old)
    assert "POSITION" not in old and "OF_LOITER" not in old  # numbers long removed
    new = selectable_modes("ardupilot", copter, (4, 5, 7))
    assert "AUTO_RTL" in new and "TURTLE" in new and "AUTOROTATE" not in new  # a helicopter's
    assert "AUTOROTATE" in selectable_modes("ardupilot", mavlink.MAV_TYPE_HELICOPTER, (4, 5, 7))
    plane = selectable_modes("ardupilot", mavlink.MAV_TYPE_FIXED_WING, (4, 0, 7))
    assert "THERMAL" not in plane and "INITIALISING" not in plane and "TAKEOFF" in plane


def test_the_panel_shows_the_simulators_fix_and_speeds_and_the_log_ranks_messages(singapore, tmp_path):
    async def go():
        with simulated_copter(singapore, speedup=1.0) as session:
            app = VantageApp(singapore, SPEC, session, out_dir=tmp_path)
            async with app.run_test(size=SIZE) as pilot:
                await until(pilot, lambda: session.vehicle.state.gps_fix != "", 10, "GPS_RAW_INT")
                speed = lambda: math.isfinite(session.vehicle.state.groundspeed_m_s)  # noqa: E731
                await until(pilot, speed, 10, "VFR_HUD")
                assert "sats" in "\n".join(flight_lines(session.vehicle.state))
                session.sim.say(mavlink.MAV_SEVERITY_EMERGENCY, "Potential Thrust Loss")
                await until(pilot, lambda: any("Thrust Loss" in e for e in app.events), 5, "the text")
                assert any("b white on red" in e and "Thrust Loss" in e for e in app.events)
                await asyncio.to_thread(session.vehicle.set_mode, "BRAKE")
                await until(pilot, lambda: any("-> BRAKE" in e for e in app.events), 5, "the mode change")
                # GPS-denied: the EKF's flags say the position is relative only
                await until(pilot, lambda: session.vehicle.state.ekf_flags >= 0, 5, "EKF_STATUS_REPORT")
                assert "relative only" in nav_source_text(session.vehicle.state)
                await until(pilot, lambda: session.vehicle.state.target_distance_m == 0, 5, "NAV_CONTROLLER")
                # the mode picker lists the firmware's own modes (the simulator plays 4.5.7)
                await pilot.press("v", "M")
                await until(pilot, lambda: isinstance(app.screen, ModeScreen), 5, "the mode list")
                assert "4.5.7" in app.screen.release and "AUTO_RTL" in app.screen.names
                assert "AUTOROTATE" not in app.screen.names
                await pilot.press("escape")

    asyncio.run(go())
