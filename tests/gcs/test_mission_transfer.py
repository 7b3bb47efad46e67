"""Mission transfer: against MAVSDK's MissionRawServer, and over links that lose, delay,
duplicate and reorder packets. Every upload ends verified with identical items, or fails
with a clear error — never a success for a mission the vehicle does not hold."""

from __future__ import annotations

import threading
import time

import pytest

from gcs.link import Link, NoVehicleError
from gcs.mission_transfer import (
    MissionClient,
    TransferCancelled,
    TransferRejected,
    TransferTimeout,
    same_items,
)
from gcs.mock_links import FaultModel, UdpRelay, memory_link_pair
from gcs.sim.mission_peer import MissionPeer
from missions.items import (
    Mission,
    do_jump,
    fence_circle,
    fence_polygon_vertex,
    rally_point,
    takeoff,
    waypoint,
)


def flight_plan(n: int, seed: int = 0) -> Mission:
    items = [takeoff(1.2841, 103.8515, 20.0)]
    items += [
        waypoint(1.2841 + 1e-5 * (i + seed), 103.8515 + 2e-5 * i, 30.0 + 0.37 * i, hold_s=i % 3)
        for i in range(n - 2)
    ]
    items.append(do_jump(1, 2))
    return Mission(tuple(items), home=(1.2841, 103.8515, 12.0))


@pytest.fixture
def memory_vehicle(request):
    """(link, vehicle info, peer, gcs connection) over an in-memory link with the given faults."""
    faults, conventions = getattr(request, "param", (FaultModel(), "px4"))
    gcs_conn, vehicle_conn = memory_link_pair(faults)
    peer = MissionPeer(vehicle_conn, conventions)
    link = Link(gcs_conn)
    try:
        yield link, link.wait_vehicle(5.0), peer, gcs_conn
    finally:
        link.close()
        peer.stop()


FAULTS = [
    (
        FaultModel(
            corrupt=0.02,
            drop=loss,
            delay_s=0.005,
            jitter_s=0.004,
            duplicate=0.05,
            reorder=0.05,
            reorder_delay_s=0.01,
            seed=seed,
        ),
        conv,
    )
    for loss, seed, conv in [
        (0.0, 1, "px4"),
        (0.1, 2, "ardupilot"),
        (0.2, 3, "px4"),
        (0.3, 4, "ardupilot"),
        (0.3, 5, "px4"),
    ]
]


@pytest.mark.parametrize("memory_vehicle", FAULTS, indirect=True, ids=lambda f: f"loss{f[0].drop}-{f[1]}")
def test_upload_over_faulty_link_is_verified_identical(memory_vehicle):
    link, target, peer, _ = memory_vehicle
    mission = flight_plan(40, seed=int(peer.store.conventions == "px4"))
    client = MissionClient(link, target)
    result = client.upload(mission)
    assert result.verified and result.items == 40
    stored = peer.store.missions[0]
    expected = [i for i in client_wire(mission, peer.store.conventions)]
    assert same_items(expected, stored, peer.store.conventions) is None
    # and a fresh download gives back the mission as planned
    back = client.download()
    assert [(i.command, i.x, i.y) for i in back.items] == [(i.command, i.x, i.y) for i in mission.items]


def client_wire(mission, conventions):
    from gcs.mission_transfer import wire_items

    return wire_items(mission, conventions)


@pytest.mark.parametrize("memory_vehicle", [(FaultModel(delay_s=0.002), "px4")], indirect=True)
def test_fence_and_rally_and_clear(memory_vehicle):
    link, target, peer, _ = memory_vehicle
    client = MissionClient(link, target)
    square = [(1.283, 103.850), (1.286, 103.850), (1.286, 103.853), (1.283, 103.853)]
    fence = Mission(
        tuple([fence_polygon_vertex(a, b, 4) for a, b in square] + [fence_circle(1.2845, 103.852, 30.0)]), 1
    )
    rally = Mission((rally_point(1.285, 103.851, 40.0), rally_point(1.284, 103.852, 45.0)), 2)
    assert client.upload(fence).verified and client.upload(rally).verified
    assert len(peer.store.missions[1]) == 5 and len(peer.store.missions[2]) == 2
    assert same_items(list(client.download(1).items), list(fence.items), "px4") is None
    assert client.clear(1).items == 0 and peer.store.missions[1] == [] and len(peer.store.missions[2]) == 2


@pytest.mark.parametrize("memory_vehicle", [(FaultModel(delay_s=0.002), "px4")], indirect=True)
def test_failed_upload_keeps_the_old_mission(memory_vehicle, monkeypatch):
    link, target, peer, gcs_conn = memory_vehicle
    client = MissionClient(link, target)
    old = flight_plan(10)
    client.upload(old)
    client.stall_timeout_s = 1.0
    progress = []

    def cut_after_five(phase, done, total):
        progress.append(done)
        if done == 5:
            gcs_conn.set_faults(FaultModel(drop=1.0))

    with pytest.raises(TransferTimeout, match="no reply to item"):
        client.upload(flight_plan(30, seed=7), progress=cut_after_five)
    assert len(peer.store.missions[0]) == 10, "the vehicle must keep its previous mission"
    assert same_items(client_wire(old, "px4"), peer.store.missions[0], "px4") is None


@pytest.mark.parametrize("memory_vehicle", [(FaultModel(delay_s=0.002), "px4")], indirect=True)
def test_rejection_is_readable(memory_vehicle):
    link, target, peer, _ = memory_vehicle
    peer.store.capacity = 5
    with pytest.raises(TransferRejected, match="MAV_MISSION_NO_SPACE"):
        MissionClient(link, target).upload(flight_plan(10))


@pytest.mark.parametrize("memory_vehicle", [(FaultModel(delay_s=0.002), "px4")], indirect=True)
def test_cancel(memory_vehicle):
    link, target, peer, _ = memory_vehicle
    cancel = threading.Event()
    with pytest.raises(TransferCancelled):
        MissionClient(link, target).upload(
            flight_plan(50), cancel=cancel, progress=lambda p, d, t: d == 10 and cancel.set()
        )
    assert _wait(lambda: peer.store._rx is None), "the vehicle must drop the cancelled transfer"
    assert peer.store.missions[0] == []


def test_no_vehicle_is_a_clear_error():
    gcs_conn, _ = memory_link_pair()
    with Link(gcs_conn) as link, pytest.raises(NoVehicleError, match="no vehicle heartbeat"):
        link.wait_vehicle(0.3)


# --- MAVSDK's vehicle-side MissionRawServer: an independent implementation ---------------


@pytest.fixture
def mavsdk_vehicle():
    from tests.mavsdk_peers import MavsdkVehicle

    vehicle = MavsdkVehicle()
    yield vehicle
    vehicle.close()


def _wait(cond, timeout_s=5.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.02)
    return False


def test_against_mavsdk_server_all_types(mavsdk_vehicle):
    with Link.open(f"udpout:127.0.0.1:{mavsdk_vehicle.port}") as link:
        target = link.wait_vehicle(10.0)
        client = MissionClient(link, target)
        mission = flight_plan(25)
        result = client.upload(mission)
        assert result.verified and _wait(lambda: mavsdk_vehicle.incoming)
        plan = mavsdk_vehicle.incoming[-1][1]
        assert [(i.command, i.x, i.y) for i in plan.mission_items] == [
            (i.command, i.x, i.y) for i in mission.items
        ]
        assert same_items(list(client.download().items), list(mission.items), "other") is None
        fence = Mission((fence_circle(1.2845, 103.852, 30.0),), 1)
        rally = Mission((rally_point(1.285, 103.851, 40.0),), 2)
        assert client.upload(fence).verified and client.upload(rally).verified
        assert same_items(list(client.download(2).items), list(rally.items), "other") is None
        assert client.clear().items == 0 and _wait(lambda: mavsdk_vehicle.cleared)
        assert client.download().items == ()


def test_against_mavsdk_server_through_lossy_relay(mavsdk_vehicle):
    faults = FaultModel(drop=0.1, delay_s=0.01, jitter_s=0.005, duplicate=0.02, seed=11)
    with (
        UdpRelay(("127.0.0.1", mavsdk_vehicle.port), faults) as relay,
        Link.open(f"udpout:127.0.0.1:{relay.front_port}") as link,
    ):
        target = link.wait_vehicle(10.0)
        mission = flight_plan(60, seed=3)
        result = MissionClient(link, target).upload(mission)
        assert result.verified and result.retries > 0 and relay.stats["dropped"] > 0
        assert _wait(lambda: mavsdk_vehicle.incoming)
        assert len(mavsdk_vehicle.incoming[-1][1].mission_items) == 60


@pytest.mark.parametrize("memory_vehicle", [(FaultModel(delay_s=0.002), "px4")], indirect=True)
def test_download_resumes_after_the_vehicle_goes_silent(memory_vehicle, monkeypatch):
    link, target, _, gcs_conn = memory_vehicle
    client = MissionClient(link, target)
    mission = flight_plan(30)
    client.upload(mission, verify=False)
    client.restart_after_s = 0.2
    silenced = []

    def silence_once(phase, done, total):
        if done == 10 and not silenced:
            silenced.append(True)
            gcs_conn.set_faults(FaultModel(drop=1.0))
            threading.Timer(0.4, gcs_conn.set_faults, args=(FaultModel(delay_s=0.002),)).start()

    back = client.download(progress=silence_once)
    assert silenced and same_items(list(back.items), list(mission.items), "px4") is None


def test_a_stray_mission_error_while_a_download_opens_is_not_the_vehicles_refusal(singapore):
    """ArduPilot answers an upload's late repeat of its last item with MAV_MISSION_ERROR;
    one arriving while the verifying download opens must not read as the download refused
    (a fresh CI run's demo failed "vehicle refused MISSION_COUNT" so, through 2 % loss)."""
    from gcs.mavlink import mavlink
    from gcs.sim.config import SimConfig
    from gcs.sim.in_process import start_simulated

    with start_simulated(None, SimConfig(speedup=10), FaultModel(delay_s=0.05)) as s:
        s.vehicle.upload(flight_plan(5))

        def stray() -> None:  # from the vehicle's side, before its answer to the list request
            time.sleep(0.01)
            s.sim.conn.mav.mission_ack_send(255, 0, mavlink.MAV_MISSION_ERROR, 0)

        threading.Thread(target=stray, daemon=True).start()
        got = s.vehicle.missions.download()
        assert len(got.items) == 5
