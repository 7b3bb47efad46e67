"""Sharing ArduCopter 4.0.7 SITL with another ground station: ArduPilot forwards a GCS's
heartbeat from SERIAL1 to SERIAL0, so a second station with Vantage's own system id (255,
MAVProxy's default too) is heard and named with the fix, and one with an id of its own is
not a warning."""

from __future__ import annotations

import time

import pytest

from gcs.link import Link
from gcs.mavlink import mavlink, mavutil


@pytest.mark.parametrize(("other_id", "warned"), [(255, True), (254, False)])
def test_another_station_with_our_id_on_sitl_is_named(sitl_copter, other_id, warned):
    said: list[str] = []
    with Link.open(sitl_copter.url, notify=said.append) as link:
        link.wait_vehicle(15)
        sitl_copter.wait_serial1()
        other = mavutil.mavlink_connection(
            sitl_copter.serial1_url, source_system=other_id, source_component=0
        )
        try:
            for _ in range(8):  # as MAVProxy: a GCS heartbeat a second (here faster)
                other.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 4)
                other.recv_match(blocking=True, timeout=0.4)
            time.sleep(1.0)
        finally:
            other.close()
    assert bool(link.same_id_stations) == warned
    assert any("uses this GCS's system id 255" in s and "--source-system" in s for s in said) == warned
