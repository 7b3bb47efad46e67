"""What differs between autopilots, as pinned down against ArduPilot 4.0.7 SITL."""

from __future__ import annotations

import math

from gcs.conventions import Autopilot, Conventions, centimetres_truncated, float32
from gcs.mavlink import mavlink
from gcs.mission_transfer import same_items, wire_items
from missions.items import Mission, MissionItem, deg_e7, waypoint


def test_autopilot_from_heartbeat():
    assert Autopilot.from_heartbeat(mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA) is Autopilot.ARDUPILOT
    assert Autopilot.from_heartbeat(mavlink.MAV_AUTOPILOT_PX4) is Autopilot.PX4
    assert Autopilot.from_heartbeat(mavlink.MAV_AUTOPILOT_GENERIC) is Autopilot.OTHER


def test_centimetre_truncation_as_sitl_stores_it():
    # values SITL returned: 40.19 -> 40.18, 55.55 -> 55.55, 30.0 -> 30.0
    assert centimetres_truncated(40.19) == 40.18
    assert centimetres_truncated(55.55) == 55.55
    assert centimetres_truncated(30.0) == 30.0
    assert centimetres_truncated(-2.345) == -2.34  # toward zero
    assert abs(float32(0.1) - 0.1) > 0  # the wire's float32 is not the double


def test_rounded_storage_verifies_and_exact_storage_is_strict():
    sent = [waypoint(1.0, 2.0, 40.19)]
    truncated = [waypoint(1.0, 2.0, centimetres_truncated(40.19))]
    assert same_items(sent, truncated, Conventions.of("ardupilot"), mavlink.MAV_MISSION_TYPE_FENCE) is None
    assert same_items(sent, truncated, Conventions.of("px4")) is not None
    assert same_items(sent, [waypoint(1.0, 2.0, 40.17)], "ardupilot", 1) is not None


def test_home_at_seq0_only_on_ardupilot_flight_plans():
    m = Mission((waypoint(1.0, 2.0, 30.0),), home=(1.5, 2.5, 10.0))
    ap, px4 = wire_items(m, "ardupilot"), wire_items(m, "px4")
    assert len(ap) == 2 and ap[0].x == deg_e7(1.5) and len(px4) == 1
    assert wire_items(m, "ardupilot", home=(3.0, 4.0, 0.0))[0].x == deg_e7(3.0)
    other_home = [wire_items(m, "ardupilot", home=(3.0, 4.0, 0.0))[0], ap[1]]
    assert same_items(ap, other_home, "ardupilot") is None  # seq 0 is the vehicle's
    assert same_items(ap, other_home, "ardupilot", mavlink.MAV_MISSION_TYPE_RALLY) is not None


def test_deprecated_int_frames_become_their_successors():
    for old, new in [(5, 0), (6, 3), (11, 10)]:
        assert MissionItem(16, old, x=deg_e7(1.0), y=deg_e7(2.0), z=3.0).frame == new
    assert waypoint(1.0, 2.0, 3.0).frame == mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT
    assert math.isnan(waypoint(1.0, 2.0, 3.0).param4)
