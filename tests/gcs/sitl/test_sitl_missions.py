"""The mission protocol against real ArduCopter and ArduPlane 4.0.7 SITL, and the same
tests against the built-in simulator configured as that firmware, so the fast tests keep
meaning what the real autopilot does.

What each test pins down on the real autopilot: seq 0 is the vehicle's home whatever was
sent (so it is never compared), frames 0/3 are taken where ArduPlane 4.0 refuses the _INT
frames (old files with them are converted on reading), altitudes come back truncated to
centimetres and still verify, ArduCopter takes fences in the mission protocol and
ArduPlane 4.0 only as FENCE_POINTs (chosen by its MAV_MISSION_UNSUPPORTED), rally points
travel in the mission protocol on both, and a lossy link still ends verified.
"""

from __future__ import annotations

import dataclasses
import json

import pytest

from gcs.cli import main
from gcs.command_frames import has_position
from gcs.link import Link
from gcs.mavlink import mavlink
from gcs.mission_transfer import MissionClient, same_items, wire_items
from gcs.mock_links import FaultModel, UdpRelay, memory_link_pair, message_id
from gcs.params import ParamClient
from gcs.point_protocol import LegacyPointError
from gcs.sim.config import SimConfig
from gcs.sim.in_process import start_simulated
from gcs.sim.mission_peer import MissionPeer
from gcs.transfer_errors import TransferTimeout
from missions.formats import read_mission_file, write_mission_file
from missions.items import Mission, deg_e7, fence_circle, fence_polygon_vertex, rally_point
from tests.gcs.test_mission_transfer import flight_plan

HOME = (1.2865, 103.8543)
SQUARE = [(1.2855, 103.8533), (1.2875, 103.8533), (1.2875, 103.8553), (1.2855, 103.8553)]


@pytest.fixture(params=["simulator", "sitl"])
def copter_link(request):
    """A link to an ArduCopter: the built-in simulator's, or real SITL's."""
    if request.param == "sitl":
        with Link.open(request.getfixturevalue("sitl_copter").url) as link:
            yield link
        return
    with start_simulated(None, SimConfig(vehicle="copter", autopilot="ardupilot")) as session:
        yield session.link


@pytest.fixture(params=["simulator", "sitl"])
def plane_link(request):
    """A link to an ArduPlane 4.0: the built-in simulator with its legacy fence, or real SITL's."""
    if request.param == "sitl":
        with Link.open(request.getfixturevalue("sitl_plane").url) as link:
            yield link
        return
    config = SimConfig(vehicle="plane", autopilot="ardupilot", legacy_fence=True)
    with start_simulated(None, config) as session:
        yield session.link


def _client(link: Link) -> MissionClient:
    return MissionClient(link, link.wait_vehicle(15.0))


def _polygon_fence() -> Mission:
    return Mission(tuple(fence_polygon_vertex(a, b, 4) for a, b in SQUARE), mavlink.MAV_MISSION_TYPE_FENCE)


def test_cli_upload_to_arducopter_verifies_everything_but_its_home(sitl_copter, tmp_path, capsys):
    plan = tmp_path / "m.waypoints"
    write_mission_file(plan, {"mission": flight_plan(30)})
    tlog = tmp_path / "upload.tlog"
    assert (
        main(["mission", "upload", str(plan), "--connect", sitl_copter.url, "--json", "--tlog", str(tlog)])
        == 0
    )
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["ok"] and out["verified"] and out["items"] == 30, out
    # the session's telemetry log, as pymavlink reads it: both sides of the transfer
    from gcs.mavlink import mavutil

    assert f"telemetry log {tlog}" in captured.err
    log, kinds = mavutil.mavlink_connection(str(tlog)), []
    while (m := log.recv_match()) is not None:
        kinds.append(m.get_type())
    assert "BAD_DATA" not in kinds
    assert kinds.count("MISSION_ITEM_INT") >= 31 * 2  # ours, and SITL's for the verification
    assert {"MISSION_COUNT", "MISSION_ACK", "HEARTBEAT", "MISSION_REQUEST_INT"} <= set(kinds)

    got = tmp_path / "got.plan"
    assert main(["mission", "download", "--connect", sitl_copter.url, "-o", str(got)]) == 0
    back = read_mission_file(got)["mission"]
    sent = flight_plan(30)
    assert [(i.command, i.x, i.y) for i in back.items] == [(i.command, i.x, i.y) for i in sent.items]
    # the home that came back is the vehicle's own (SITL's start location), not the file's
    assert back.home is not None and abs(back.home[0] - HOME[0]) < 1e-4 and abs(back.home[1] - HOME[1]) < 1e-4
    assert abs(back.home[0] - sent.home[0]) > 1e-3


def test_seq0_is_the_vehicles_home_and_is_not_compared(copter_link):
    client = _client(copter_link)
    home = client.vehicle_home()
    assert home is not None
    mission = flight_plan(5)
    mission_no_home = Mission(mission.items)  # a file without a home: the vehicle's is sent
    assert wire_items(mission_no_home, client.conv, home)[0].x == deg_e7(home[0])
    assert client.upload(mission_no_home).verified
    stored = client.download()
    assert stored.home is not None and abs(stored.home[0] - home[0]) < 1e-6
    # a file with its own home, far from the vehicle's: the vehicle keeps its own at seq 0
    # and the rest verifies
    mission = Mission(mission.items, home=(home[0] + 0.01, home[1] - 0.01, 5.0))
    assert client.upload(mission).verified
    sent = wire_items(mission, client.conv)
    held = wire_items(client.download(), client.conv)  # the vehicle's home at seq 0
    assert (held[0].x, held[0].y) != (sent[0].x, sent[0].y)
    assert same_items(sent, held, client.conv) is None


def test_old_int_frames_are_converted_and_arduplane_takes_them(plane_link, tmp_path):
    # a .waypoints file as older tools wrote it: frame 6 (GLOBAL_RELATIVE_ALT_INT)
    wpl = tmp_path / "old.waypoints"
    lines = ["QGC WPL 110", f"0\t1\t0\t16\t0\t0\t0\t0\t{HOME[0]}\t{HOME[1]}\t10\t1"]
    lines.append(f"1\t0\t6\t22\t15\t0\t0\t0\t{HOME[0]}\t{HOME[1]}\t40.19\t1")
    lines.append(f"2\t0\t6\t16\t0\t0\t0\t0\t{HOME[0] + 0.002}\t{HOME[1]}\t55.55\t1")
    wpl.write_text("\n".join(lines) + "\n")
    mission = read_mission_file(wpl)["mission"]
    assert {i.frame for i in mission.items} == {mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT}
    client = _client(plane_link)
    result = client.upload(mission)
    assert result.verified
    stored = client.download()
    # stored truncated to whole centimetres (40.19 m as float32 is 40.18999 m)
    assert [round(i.z, 2) for i in stored.items] == [40.18, 55.55]


def test_an_int_frame_on_the_wire_is_what_arduplane_refuses(plane_link):
    """Why the frames are converted: the probe the issue describes, made directly."""
    link = plane_link
    target = link.wait_vehicle(15.0)
    sub = link.subscribe({"MISSION_REQUEST", "MISSION_REQUEST_INT", "MISSION_ACK"})
    link.send(link.mav.mission_count_encode(target.system_id, target.component_id, 2, 0))
    results = []
    for _ in range(40):
        msg = sub.get(1.0)
        if msg is None:
            break
        if msg.get_type() == "MISSION_ACK":
            results.append(msg.type)
            break
        link.send(
            link.mav.mission_item_int_encode(
                *(target.system_id, target.component_id, msg.seq, 6, 16, 0, 1, 0, 0, 0, 0),
                *(deg_e7(HOME[0]), deg_e7(HOME[1]), 30.0, 0),
            )
        )
    link.unsubscribe(sub)
    assert results == [mavlink.MAV_MISSION_UNSUPPORTED_FRAME]


def test_arducopter_takes_fence_and_rally_in_the_mission_protocol(copter_link):
    fence = _polygon_fence().with_items(
        [*_polygon_fence().items, fence_circle(1.2866, 103.8544, 20.0, False)]
    )
    rally = Mission((rally_point(1.2860, 103.8540, 40.0), rally_point(1.2870, 103.8550, 45.0)), 2)
    client = _client(copter_link)
    r = client.upload(fence)
    assert r.verified and r.protocol == "mission"
    assert same_items(list(client.download(1).items), list(fence.items), client.conv, 1) is None
    assert client.upload(rally).verified
    assert client.clear(1).items == 0 and client.download(1).items == ()


def test_arduplane_fence_goes_as_fence_points(plane_link):
    link = plane_link
    client = _client(link)
    params = ParamClient(link, client.target)
    action_before = params.get("FENCE_ACTION")
    r = client.upload(_polygon_fence())
    assert r.verified and r.protocol == "FENCE_POINT"
    assert params.get("FENCE_TOTAL") == 6  # return point, 4 vertices, the closing vertex
    assert params.get("FENCE_ACTION") == action_before  # restored after the upload
    back = client.download(1)
    vertices = [(i.lat_deg, i.lon_deg) for i in back.items if i.command == 5001]
    assert len(vertices) == 4
    assert all(
        abs(a - c) < 2e-6 and abs(b - d) < 2e-6 for (a, b), (c, d) in zip(vertices, SQUARE, strict=True)
    )
    # a circle cannot be a FENCE_POINT: refused before anything is sent, the fence kept
    with pytest.raises(LegacyPointError, match="cannot be stored"):
        client.upload(
            _polygon_fence().with_items([*_polygon_fence().items, fence_circle(1.2866, 103.85, 20.0, False)])
        )
    assert params.get("FENCE_TOTAL") == 6
    rally = Mission((rally_point(1.2860, 103.8540, 40.0),), 2)
    assert client.upload(rally).protocol == "mission"


def test_lossy_link_to_arducopter_ends_verified(sitl_copter):
    """30 % loss each way through a UDP relay in front of SITL: the upload is verified, and
    what the vehicle holds is exactly the mission."""
    port = int(sitl_copter.url.rsplit(":", 1)[1])
    faults = FaultModel(drop=0.3, delay_s=0.005, jitter_s=0.002, seed=5)
    with UdpRelay(("127.0.0.1", port), faults, back_sends=True) as relay:
        with Link.open(f"udpout:127.0.0.1:{relay.front_port}") as link:
            client = _client(link)
            mission = flight_plan(60, seed=2)
            result = client.upload(mission)
            assert result.verified and result.retries > 0 and relay.stats["dropped"] > 0
        with Link.open(f"udpout:127.0.0.1:{relay.front_port}") as link:
            client = _client(link)
            client_items = wire_items(mission, client.conv)
            stored = wire_items(client.download(), client.conv)
            assert same_items(client_items, stored, client.conv) is None


def test_a_failed_transfer_reports_what_it_spent(sitl_copter):
    with Link.open(sitl_copter.url) as link:
        client = _client(link)
        client.stall_timeout_s = 1.0
        link.conn.mav.send = lambda *a, **k: None  # the GCS goes deaf-mute: nothing leaves
        with pytest.raises(TransferTimeout) as info:
            client.upload(flight_plan(10))
        exc = info.value
        assert exc.retries > 0 and exc.seconds >= 1.0, (exc.retries, exc.seconds)


def _no_mission_acks(packet: bytes) -> bool:
    return message_id(packet) == mavlink.MAVLINK_MSG_ID_MISSION_ACK


@pytest.mark.parametrize("verify", [False, True], ids=["no-verify", "verify"])
def test_a_lost_final_ack_is_settled_by_asking_the_vehicle(sitl_copter, verify):
    """Every MISSION_ACK from the vehicle lost on the way: the upload is not repeated (one
    attempt) and ends as done because the vehicle's count and a download say it holds the
    mission, which the SITL itself confirms over a clean link."""
    port = int(sitl_copter.url.rsplit(":", 1)[1])
    faults_back = FaultModel(delay_s=0.002, drop_if=_no_mission_acks)
    mission = flight_plan(20, seed=int(verify))
    with (
        UdpRelay(("127.0.0.1", port), FaultModel(delay_s=0.002), faults_back, back_sends=True) as relay,
        Link.open(f"udpout:127.0.0.1:{relay.front_port}") as link,
    ):
        result = _client(link).upload(mission, verify=verify)
    assert result.final_ack_lost and result.attempts == 1 and result.verified == verify
    with Link.open(sitl_copter.url) as link:
        client = _client(link)
        assert (
            same_items(
                wire_items(mission, client.conv), wire_items(client.download(), client.conv), client.conv
            )
            is None
        )


@pytest.mark.parametrize("verify", [False, True], ids=["no-verify", "verify"])
def test_a_lost_final_ack_on_the_simulator_is_settled_the_same_way(verify):
    gcs_end, vehicle_end = memory_link_pair(
        FaultModel(delay_s=0.001), faults_back=FaultModel(delay_s=0.001, drop_if=_no_mission_acks)
    )
    peer = MissionPeer(vehicle_end, "ardupilot")
    try:
        with Link(gcs_end) as link:
            result = _client(link).upload(flight_plan(20), verify=verify)
        assert result.final_ack_lost and result.attempts == 1 and peer.store.uploads_completed == 1
    finally:
        peer.stop()


def test_rally_points_go_as_rally_points_where_the_mission_protocol_refuses_them():
    """ArduPilot before 4.0 (no SITL of it here: the simulator as that firmware)."""
    config = SimConfig(vehicle="plane", autopilot="ardupilot", legacy_fence=True, legacy_rally=True)
    rally = Mission((rally_point(1.2860, 103.8540, 40.0), rally_point(1.2870, 103.8550, 45.0)), 2)
    with start_simulated(None, config) as session:
        client = _client(session.link)
        r = client.upload(rally)
        assert r.verified and r.protocol == "RALLY_POINT"
        assert ParamClient(session.link, client.target).get("RALLY_TOTAL") == 2
        back = client.download(2)
        assert [(i.x, i.y, round(i.z)) for i in back.items] == [(i.x, i.y, round(i.z)) for i in rally.items]
        assert client.clear(2).items == 0 and client.download(2).items == ()


# --- files as other ground stations write them (written here from their documented formats) --


def _mission_planner_waypoints(path):
    """A .waypoints file as Mission Planner writes it: home on line 0 in frame 0, every item
    in frame 3 (GLOBAL_RELATIVE_ALT) whether or not it has a position, zeros where unused."""
    lat, lon = HOME
    rows = [
        (0, 1, 0, 16, 0, 0, 0, 0, lat, lon, 10.0),
        (1, 0, 3, 22, 0, 0, 0, 0, lat, lon, 30.0),  # take-off
        (2, 0, 3, 16, 0, 0, 0, 0, lat + 0.0010, lon, 30.0),
        (3, 0, 3, 178, 1, 8, -1, 0, 0, 0, 0),  # DO_CHANGE_SPEED ground 8 m/s
        (4, 0, 3, 16, 0, 0, 0, 0, lat + 0.0010, lon + 0.0010, 35.0),
        (5, 0, 3, 183, 9, 1500, 0, 0, 0, 0, 0),  # DO_SET_SERVO 9 to 1500 us
        (6, 0, 3, 177, 2, 1, 0, 0, 0, 0, 0),  # DO_JUMP to line 2, once
        (7, 0, 3, 20, 0, 0, 0, 0, 0, 0, 0),  # RTL
    ]
    lines = ["QGC WPL 110"] + [
        "\t".join([*(str(v) for v in r[:4]), *(f"{v:.8f}" for v in r[4:]), "1"]) for r in rows
    ]
    path.write_text("\r\n".join(lines) + "\r\n")  # Mission Planner runs on Windows
    return path


def _qgroundcontrol_plan(path):
    """A .plan file as QGroundControl writes it: simple items, DO_ commands and RTL in frame 2
    (MAV_FRAME_MISSION), null for a parameter left at its default."""
    lat, lon = HOME

    def item(jump_id, command, frame, params):
        return {
            "autoContinue": True,
            "command": command,
            "doJumpId": jump_id,
            "frame": frame,
            "params": params,
            "type": "SimpleItem",
        }

    items = [
        item(1, 22, 3, [0, 0, 0, None, lat, lon, 30]),
        item(2, 16, 3, [0, 0, 0, None, lat + 0.0010, lon, 30]),
        item(3, 178, 2, [1, 8, -1, 0, 0, 0, 0]),
        item(4, 16, 3, [0, 0, 0, None, lat + 0.0010, lon + 0.0010, 35]),
        item(5, 20, 2, [0, 0, 0, 0, 0, 0, 0]),
    ]
    doc = {
        "fileType": "Plan",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": 15,
            "firmwareType": 3,
            "hoverSpeed": 5,
            "items": items,
            "plannedHomePosition": [lat, lon, 10],
            "vehicleType": 2,
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    }
    path.write_text(json.dumps(doc, indent=4))
    return path


@pytest.mark.parametrize("writer", [_mission_planner_waypoints, _qgroundcontrol_plan])
def test_other_ground_stations_files_verify_on_what_the_vehicle_means(copter_link, tmp_path, writer):
    """RTL and DO_ commands come back in the vehicle's own frame (ArduPilot: 0), which the
    verification does not count as a difference; their parameters still must match."""
    path = writer(tmp_path / ("m.waypoints" if writer is _mission_planner_waypoints else "m.plan"))
    mission = read_mission_file(path)["mission"]
    client = _client(copter_link)
    result = client.upload(mission)
    assert result.verified
    stored = client.download()
    positionless = [i for i in stored.items if not has_position(i.command)]
    assert positionless and {i.frame for i in positionless} == {mavlink.MAV_FRAME_GLOBAL}
    assert {i.frame for i in mission.items if not has_position(i.command)} != {mavlink.MAV_FRAME_GLOBAL}
    # the frame is forgiven, nothing else is: a changed speed is still a difference
    sent = wire_items(mission, client.conv)
    changed = [dataclasses.replace(i, param2=9.0) if i.command == 178 else i for i in sent]
    held = wire_items(stored, client.conv)
    assert same_items(sent, held, client.conv) is None
    assert "param2" in same_items(changed, held, client.conv)


def test_the_plane_takes_a_mission_planner_file_too(plane_link, tmp_path):
    mission = read_mission_file(_mission_planner_waypoints(tmp_path / "m.waypoints"))["mission"]
    assert _client(plane_link).upload(mission).verified
