"""Replaying a telemetry log: the vehicle's packets at their recorded pace (scaled), the
recording ground station's own skipped, and a Vehicle (what the TUI watches) fed by it."""

from __future__ import annotations

import time

import pytest

from gcs.link import Link
from gcs.mavlink import mavlink
from gcs.mock_links import free_udp_port
from gcs.replay import ReplaySession, read_tlog, replay
from gcs.tlog import TlogWriter
from planning.errors import InputError


def _recording(path, seconds: float = 2.0, hz: float = 10.0):
    """A vehicle (system 1) at 1.2865, 103.8543 climbing, heard by a GCS (255) that spoke too."""
    writer = TlogWriter(path)
    vehicle, gcs = mavlink.MAVLink(None, 1, 1), mavlink.MAVLink(None, 255, 190)
    t0 = 1_700_000_000.0
    n = int(seconds * hz)
    for k in range(n):
        t = t0 + k / hz
        if k % int(hz) == 0:
            hb = vehicle.heartbeat_encode(
                mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, 217, 4, 4
            )
            writer.record(hb.pack(vehicle), t)
            writer.record(gcs.heartbeat_encode(6, 8, 0, 0, 4).pack(gcs), t)
        pos = vehicle.global_position_int_encode(
            k * 100, int(1.2865e7), int(103.8543e7), 10_000, k * 100, 0, 0, 0, 0
        )
        writer.record(pos.pack(vehicle), t)
    writer.close()
    return n


def test_the_vehicles_side_is_played_in_order_at_the_asked_speed(tmp_path):
    path = tmp_path / "flight.tlog"
    n = _recording(path)
    port = free_udp_port()
    with Link.open(f"udpin:127.0.0.1:{port}", heartbeat_hz=0) as link:
        sub = link.subscribe({"GLOBAL_POSITION_INT", "HEARTBEAT"})
        report = replay(path, f"udpout:127.0.0.1:{port}", speed=4.0)
        time.sleep(0.2)
        got = []
        while (m := sub.get(0.05)) is not None:
            got.append(m)
    assert report.packets == n + 2 and report.skipped == 2  # 2 heartbeats of the recording GCS
    assert 0.9 * 1.9 / 4 < report.seconds < 1.9 / 4 + 1.0  # 1.9 s recorded, played 4x
    boots = [m.time_boot_ms for m in got if m.get_type() == "GLOBAL_POSITION_INT"]
    assert boots == sorted(boots) and len(boots) >= n - 2  # in order (the first may beat the bind)
    assert all(m.get_srcSystem() == 1 for m in got)


def test_a_replayed_flight_is_a_vehicle_to_watch(tmp_path):
    path = tmp_path / "flight.tlog"
    _recording(path, seconds=3.0)
    session = ReplaySession(path, speed=2.0)
    try:
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and session.vehicle.state.mode != "GUIDED":
            time.sleep(0.05)
        st = session.vehicle.state
        assert st.mode == "GUIDED" and st.armed and abs(st.lat_deg - 1.2865) < 1e-6
    finally:
        session.close()


def test_a_file_that_is_not_a_tlog_is_one_clear_error(tmp_path):
    bad = tmp_path / "notes.tlog"
    bad.write_text("not telemetry\n")
    with pytest.raises(InputError, match="no MAVLink packets"):
        read_tlog(bad)
    with pytest.raises(InputError, match="telemetry log not found"):
        read_tlog(tmp_path / "missing.tlog")


def test_every_ground_station_is_skipped_by_its_heartbeats_type_and_silences_cut(tmp_path):
    """Two sessions in one log, 40 s apart, with another station (254) forwarded in the
    first: only the vehicle plays, and --max-gap-s 0.5 makes the 40 s a half second."""
    path = tmp_path / "two.tlog"
    writer = TlogWriter(path)
    vehicle, other = mavlink.MAVLink(None, 1, 1), mavlink.MAVLink(None, 254, 190)
    t0 = 1_700_000_000.0
    for session_start in (t0, t0 + 40.0):
        for k in range(5):
            t = session_start + k * 0.1
            hb = vehicle.heartbeat_encode(2, 3, 0, 0, 4)
            writer.record(hb.pack(vehicle), t)
            if session_start == t0:
                writer.record(other.heartbeat_encode(mavlink.MAV_TYPE_GCS, 8, 0, 0, 4).pack(other), t)
                writer.record(other.param_request_list_encode(1, 1).pack(other), t)  # its request
    writer.close()
    port = free_udp_port()
    with Link.open(f"udpin:127.0.0.1:{port}", heartbeat_hz=0) as link:
        sub = link.subscribe()
        report = replay(path, f"udp:127.0.0.1:{port}", speed=1.0, max_gap_s=0.5)  # udp: sends, as --out
        time.sleep(0.2)
        got = []
        while (m := sub.get(0.05)) is not None:
            got.append(m)
    assert report.packets == 10 and report.skipped == 10 and report.gaps_cut == 1
    assert report.seconds < 0.4 + 0.5 + 1.0 and report.recorded_s > 40
    assert {m.get_srcSystem() for m in got} == {1} and "PARAM_REQUEST_LIST" not in {m.get_type() for m in got}


def test_replay_cli_reports_what_it_skipped_and_cut(tmp_path, capsys):
    from gcs.cli import main

    path = tmp_path / "flight.tlog"
    _recording(path, seconds=1.0)
    port = free_udp_port()
    assert (
        main(
            ["replay", str(path), "--out", f"udpout:127.0.0.1:{port}", "--max-gap-s", "0.05", "--speed", "5"]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "1 from ground stations skipped" in out and "9 silences cut to 0.05 s" in out
