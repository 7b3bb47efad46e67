"""Telemetry folds a vehicle's messages into one typed state and measures the link."""

from __future__ import annotations

import time

import pytest

from gcs.link import Link
from gcs.mavlink import mavlink
from gcs.mock_links import FaultModel, memory_link_pair
from gcs.mode_name import ModeName
from gcs.telemetry import Telemetry, VehicleState
from missions.autopilot import Autopilot
from missions.behaviour import Behaviour
from missions.landed_state import LandedState


def _wait(pred, timeout_s=3.0):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.02)
    return False


def test_state_follows_the_vehicles_messages():
    gcs_conn, vehicle = memory_link_pair()
    with Link(gcs_conn, heartbeat_hz=0) as link, Telemetry(link, 1) as tel:
        m = vehicle.mav
        m.heartbeat_send(
            mavlink.MAV_TYPE_QUADROTOR,
            mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
            mavlink.MAV_MODE_FLAG_SAFETY_ARMED,
            4,
            4,
        )
        m.global_position_int_send(1000, int(1.2841e7), int(103.8515e7), 45_000, 30_000, 0, 0, 0, 9000)
        m.attitude_send(1000, 0.1, -0.05, 3.5, 0, 0, 0)
        m.sys_status_send(0, 0, 0, 500, 15_800, -1, 76, 0, 0, 0, 0, 0, 0)
        m.extended_sys_state_send(0, mavlink.MAV_LANDED_STATE_IN_AIR)
        m.mission_current_send(3)
        m.mission_item_reached_send(2)
        m.statustext_send(mavlink.MAV_SEVERITY_WARNING, b"low battery")
        assert _wait(lambda: tel.snapshot().status_texts)
        s = tel.snapshot()
        assert s.armed and s.mav_type == "MAV_TYPE_QUADROTOR" and s.autopilot is Autopilot.ARDUPILOT
        assert s.lat_deg == pytest.approx(1.2841) and s.alt_rel_m == pytest.approx(30.0)
        assert s.heading_deg == pytest.approx(90.0) and s.yaw_deg == pytest.approx(200.535, abs=0.01)
        assert s.battery_v == pytest.approx(15.8) and s.battery_pct == 76
        assert s.mode is ModeName.GUIDED and s.behaviour is Behaviour.GUIDED and s.mode_label == "GUIDED"
        assert s.landed_state is LandedState.IN_AIR and s.mission_current == 3 and s.mission_reached == (2,)
        assert s.status_texts == ("WARNING: low battery",) and s.link.heartbeat_age_s < 2


def test_a_mode_number_no_table_holds_reads_unknown_with_its_number():
    assert VehicleState(1).mode_label == "-"  # nothing heard yet
    gcs_conn, vehicle = memory_link_pair()
    with Link(gcs_conn, heartbeat_hz=0) as link, Telemetry(link, 1) as tel:
        vehicle.mav.heartbeat_send(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4, 0, 7, 3)
        vehicle.mav.extended_sys_state_send(0, mavlink.MAV_LANDED_STATE_IN_AIR)
        assert _wait(lambda: tel.snapshot().landed_state is LandedState.IN_AIR)
        s = tel.snapshot()
        assert s.mode is ModeName.UNKNOWN and not s.mode and s.behaviour is Behaviour.UNKNOWN
        assert s.mode_label == "mode 7" and s.custom_mode == 7 and s.autopilot is Autopilot.PX4
        vehicle.mav.extended_sys_state_send(0, 250)  # a landed state MAVLink does not define
        assert _wait(lambda: tel.snapshot().landed_state is LandedState.UNDEFINED)


def test_packet_loss_is_measured_from_sequence_gaps():
    gcs_conn, vehicle = memory_link_pair(FaultModel(), faults_back=FaultModel(drop=0.2, seed=5))
    with Link(gcs_conn, heartbeat_hz=0) as link, Telemetry(link, 1) as tel:
        for i in range(1000):
            vehicle.mav.mission_current_send(i % 100)
        assert _wait(lambda: tel.snapshot().link.packets_received + tel.snapshot().link.packets_lost >= 990)
        h = tel.snapshot().link
        assert 0.15 < h.loss_fraction < 0.25
