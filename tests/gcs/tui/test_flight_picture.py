"""The flight picture's lines and the log's ranking, from telemetry the simulator sends:
GPS fix, satellites, HDOP, EKF flags, speeds, distance from home; STATUSTEXT coloured by
severity and the vehicle's mode changes logged."""

from __future__ import annotations

import asyncio
import math

from gcs.mavlink import mavlink
from gcs.telemetry import VehicleState
from gcs.tui.app import VantageApp
from gcs.tui.flight_picture import distance_m, ekf_text, flight_lines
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

    asyncio.run(go())
