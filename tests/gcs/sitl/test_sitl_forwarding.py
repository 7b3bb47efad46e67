"""A second ground station through Vantage's forwarding (MAVProxy's ``--out``), against
ArduCopter SITL: QGroundControl's role played by a plain pymavlink client (system 254)
uploads a mission through Vantage's link, then Vantage uploads a fence over it; each sees
only its own requests and acknowledgements (the other's are forwarded, not taken), and
both end on the vehicle. (ArduPilot refuses a second partner's transfer while one runs,
"Not accepting any mission commands from this communication partner", so the two go one
after the other, as two ground stations sharing a vehicle must.)"""

from __future__ import annotations

import threading
import time

from gcs.link import Link
from gcs.mavlink import mavlink, mavutil
from gcs.mission_transfer import MissionClient
from gcs.mock_links import free_udp_port
from missions.items import Mission, fence_polygon_vertex

SQUARE = [(1.2860, 103.8538), (1.2860, 103.8548), (1.2870, 103.8548), (1.2870, 103.8538)]


def _other_gcs_uploads(conn, n: int, out: dict) -> None:
    """The mission protocol as a second GCS speaks it, by hand, with its own system id."""
    hb = conn.wait_heartbeat(timeout=15)
    sysid = hb.get_srcSystem()
    conn.mav.mission_count_send(sysid, 1, n, mavlink.MAV_MISSION_TYPE_MISSION)
    deadline = time.monotonic() + 60
    asked = set()
    while time.monotonic() < deadline:
        msg = conn.recv_match(type=["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"], timeout=1)
        if msg is None:
            if not asked:
                conn.mav.mission_count_send(sysid, 1, n, mavlink.MAV_MISSION_TYPE_MISSION)
            continue
        if getattr(msg, "mission_type", 0) != mavlink.MAV_MISSION_TYPE_MISSION:
            continue
        if msg.target_system != conn.mav.srcSystem:
            out.setdefault("not_ours", 0)
            out["not_ours"] += 1
            continue
        if msg.get_type() == "MISSION_ACK":
            if msg.type == mavlink.MAV_MISSION_INVALID_SEQUENCE:
                continue  # ArduPilot's answer to a duplicate item, not the end
            out["ack"] = msg.type
            return
        asked.add(msg.seq)
        lat, lon = int(1.2865e7) + msg.seq * 100, int(103.8543e7)
        conn.mav.mission_item_int_send(
            sysid, 1, msg.seq, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, 16, 0, 1, 0, 0, 0, 0, lat, lon, 30.0,
            mavlink.MAV_MISSION_TYPE_MISSION,
        )  # fmt: skip


def _drain_counting_not_ours(conn, out: dict) -> None:
    while msg := conn.recv_match(type=["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"], timeout=0.2):
        if msg.target_system != conn.mav.srcSystem:
            out["not_ours"] = out.get("not_ours", 0) + 1


def test_a_second_gcs_through_out_uploads_while_vantage_uploads_its_own(sitl_copter):
    port = free_udp_port()
    other = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=254, source_component=190)
    fence = Mission(tuple(fence_polygon_vertex(a, b, 4) for a, b in SQUARE), mavlink.MAV_MISSION_TYPE_FENCE)
    result: dict = {}
    try:
        with Link.open(sitl_copter.url, forward_urls=[f"udpout:127.0.0.1:{port}"]) as link:
            client = MissionClient(link, link.wait_vehicle(15.0))
            qgc = threading.Thread(target=_other_gcs_uploads, args=(other, 6, result), daemon=True)
            qgc.start()
            qgc.join(60)
            theirs_seen_by_us = link.rx_for_others
            ours = client.upload(fence)
            time.sleep(0.5)
            _drain_counting_not_ours(other, result)
            assert link.forwarder.to_others > 0 and link.forwarder.from_others > 0
            held = client.download()  # the mission the other GCS uploaded, read by Vantage
    finally:
        other.close()
    assert ours.verified
    assert result.get("ack") == mavlink.MAV_MISSION_ACCEPTED, result
    assert len(held) == 5  # the other GCS's item 0 is ArduPilot's home slot, read back as the home
    assert theirs_seen_by_us >= 7  # its 6 requests and its ACK reached Vantage's link, not its clients
    assert result.get("not_ours", 0) >= 5  # and Vantage's fence requests reached the other GCS, unused


def test_out_on_the_command_line_forwards_the_vehicle_to_another_gcs(sitl_copter, capsys):
    from gcs.cli import main

    port = free_udp_port()
    other = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=254)
    try:
        url = ["--connect", sitl_copter.url, "--no-tlog", "--out", f"udpout:127.0.0.1:{port}"]
        assert main(["param", "show", "SYSID_THISMAV", *url, "--json"]) == 0
        heard = other.recv_match(type="HEARTBEAT", timeout=5)
        values = [other.recv_match(type="PARAM_VALUE", timeout=5) for _ in range(3)]
    finally:
        other.close()
    assert heard is not None and heard.get_srcSystem() == 1  # the vehicle, through Vantage
    assert all(v is not None for v in values)  # the parameter stream Vantage asked for, shared
