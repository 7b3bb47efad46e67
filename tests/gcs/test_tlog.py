"""Telemetry logs: what pymavlink (and so MAVProxy, QGC, Mission Planner) reads back is
every packet of the session, in both directions, in order, nothing lost at the end."""

from __future__ import annotations

import time

from gcs.link import Link
from gcs.mavlink import mavlink, mavutil
from gcs.mock_links import memory_link_pair
from gcs.tlog import TlogWriter


def _read_back(path) -> list:
    log = mavutil.mavlink_connection(str(path))
    out = []
    while (m := log.recv_match()) is not None:
        if m.get_type() != "BAD_DATA":
            out.append(m)
    return out


def test_a_session_is_read_back_whole_by_pymavlink(tmp_path):
    gcs_end, vehicle_end = memory_link_pair()
    path = tmp_path / "session.tlog"
    vehicle = mavlink.MAVLink(None, 1, 1)
    with Link(gcs_end, heartbeat_hz=0, tlog=TlogWriter(path)) as link:
        for k in range(50):  # the vehicle speaks ...
            vehicle_end.write(vehicle.heartbeat_encode(2, 3, 0, k, 4).pack(vehicle))
        for k in range(20):  # ... and the GCS commands
            link.send(link.mav.command_long_encode(1, 1, 400, k, 1, 0, 0, 0, 0, 0, 0))
        deadline = time.monotonic() + 5
        while link.rx_messages < 50 and time.monotonic() < deadline:
            time.sleep(0.01)
    got = _read_back(path)
    beats = [m.custom_mode for m in got if m.get_type() == "HEARTBEAT"]
    commands = [m.confirmation for m in got if m.get_type() == "COMMAND_LONG"]
    assert beats == list(range(50)) and commands == list(range(20))
    stamps = [m._timestamp for m in got]
    assert stamps == sorted(stamps) and abs(stamps[-1] - time.time()) < 60


def test_a_log_is_complete_without_a_close(tmp_path):
    """Each record is one unbuffered write: a GCS killed mid-session leaves a whole log."""
    path = tmp_path / "killed.tlog"
    writer = TlogWriter(path)
    mav = mavlink.MAVLink(None, 255, 190)
    for k in range(10):
        writer.record(mav.heartbeat_encode(6, 8, 0, k, 4).pack(mav))
    assert [m.custom_mode for m in _read_back(path)] == list(range(10))  # read before any close
    writer.close()
