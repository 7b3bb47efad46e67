"""The shared link's safety: a heartbeat no exception stops, pymavlink never touched by two
threads at once, another ground station with Vantage's own id named, a vehicle that signs
while the link has no key named, and URLs read as MAVProxy reads them."""

from __future__ import annotations

import threading
import time

import pytest

from gcs.guarded_connection import GuardedConnection
from gcs.heartbeat import HeartbeatLoop
from gcs.link import Link
from gcs.mavlink import mavlink, mavutil
from gcs.mock_links import free_udp_port, memory_link_pair
from gcs.urls import UrlRole, open_connection, resolved
from planning.errors import InputError
from tests.gcs.sim.conftest import wait_until


def test_the_heartbeat_outlives_any_exception_says_so_once_and_keeps_its_rate():
    said: list[str] = []
    calls = {"n": 0}

    def flaky() -> None:
        calls["n"] += 1
        if 5 <= calls["n"] < 15:
            raise RuntimeError("Set changed size during iteration")

    loop = HeartbeatLoop(flaky, 0.02, on_fault=said.append)
    try:
        wait_until(
            lambda: loop.health().failures >= 10 and loop.health().sent >= 10, 5, "failures, then beats"
        )
        wait_until(lambda: len(said) == 2, 2, "the recovery note")
        health = loop.health()
    finally:
        loop.close()
    assert health.failures == 10 and not health.stalled
    assert "could not be sent (RuntimeError: Set changed size" in said[0]  # said once, not ten times
    assert "sending again (after 10 failed sends" in said[1]
    assert health.max_gap_s < 0.02 * 10 + 0.2  # the gap was the failures, not a dead thread


def test_a_heartbeat_that_keeps_failing_is_stalled_and_names_why():
    loop = HeartbeatLoop(
        lambda: (_ for _ in ()).throw(OSError("network unreachable")), 0.02, on_fault=[].append
    )
    try:
        wait_until(lambda: loop.health().failures >= 3, 2, "failures")
        health = loop.health()
    finally:
        loop.close()
    assert health.stalled and "NOT SENT" in health.describe() and "network unreachable" in health.describe()


def test_fixed_rate_is_kept_when_a_send_is_slow():
    beats: list[float] = []
    loop = HeartbeatLoop(lambda: (beats.append(time.monotonic()), time.sleep(0.03)), 0.05, on_fault=[].append)
    time.sleep(1.05)
    loop.close()
    # due every 50 ms from the start, not every 50 + 30 ms
    assert 19 <= len(beats) <= 23


class _RacyConnection:
    """A stand-in with pymavlink's udpin fault: recv adds to a set that write iterates."""

    def __init__(self) -> None:
        self.clients: set[int] = set()
        self.mav = mavlink.MAVLink(None, 255, 190)
        self.n = 0

    def recv_msg(self):
        self.n += 1
        self.clients.add(self.n)  # a new peer each time, as two vehicles' ports appear
        if len(self.clients) > 200:
            self.clients.clear()
        return None

    def write(self, _buf) -> None:
        for _ in self.clients:
            time.sleep(0)  # let the reader in, as the GIL does at any bytecode


def test_one_lock_keeps_the_reader_out_of_a_write():
    raw, guarded = _RacyConnection(), None
    guarded = GuardedConnection(raw)
    errors: list[BaseException] = []
    stop = threading.Event()

    def read() -> None:
        while not stop.is_set():
            guarded.recv_msg()

    def write() -> None:
        try:
            for _ in range(300):
                guarded.write(b"x")
        except RuntimeError as exc:
            errors.append(exc)

    reader = threading.Thread(target=read)
    reader.start()
    write()
    stop.set()
    reader.join()
    assert errors == []
    # and without the lock the same two threads do break (the test can fail)
    stop.clear()
    reader = threading.Thread(target=lambda: [raw.recv_msg() for _ in iter(lambda: stop.is_set(), True)])
    reader.start()
    try:
        with pytest.raises(RuntimeError, match="Set changed size"):
            deadline = time.monotonic() + 10.0  # a loaded machine lets the reader in less often
            while time.monotonic() < deadline:
                raw.write(b"x")
    finally:
        stop.set()
        reader.join()


def _gcs_heartbeat_from(sysid: int, compid: int = 0) -> bytes:
    other = mavlink.MAVLink(None, sysid, compid)
    return other.heartbeat_encode(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 4).pack(other)


def test_another_ground_station_with_our_id_is_named_with_the_fix():
    gcs_end, vehicle_end = memory_link_pair()
    said: list[str] = []
    with Link(gcs_end, heartbeat_hz=0, notify=said.append) as link:
        vehicle_end.write(_gcs_heartbeat_from(254))  # another GCS with an id of its own: fine
        vehicle_end.write(_gcs_heartbeat_from(255, 0))  # MAVProxy's defaults: 255, component 0
        vehicle_end.write(_gcs_heartbeat_from(255, 0))
        wait_until(lambda: link.same_id_stations, 2, "the clash")
        time.sleep(0.1)
    assert list(link.same_id_stations) == [(255, 0)]
    assert len(said) == 1 and "uses this GCS's system id 255" in said[0] and "--source-system" in said[0]


def test_an_out_peer_with_our_id_is_named_too():
    port = free_udp_port()
    said: list[str] = []
    peer = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255, source_component=0)
    gcs_end, _vehicle_end = memory_link_pair()
    try:
        link = Link(
            gcs_end,
            heartbeat_hz=0,
            forward_to=[open_connection(f"udp:127.0.0.1:{port}", role=UrlRole.OUT)],
            notify=said.append,
        )
        try:
            # udp: in --out sends (as MAVProxy's): the peer, listening, hears what the vehicle says
            _vehicle_end.write(_gcs_heartbeat_from(1))
            assert peer.recv_match(type="HEARTBEAT", blocking=True, timeout=5) is not None
            peer.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 4)
            wait_until(lambda: said, 5, "the clash on the --out side")
        finally:
            link.close()
    finally:
        peer.close()
    assert "uses this GCS's system id 255" in said[0]


def test_a_vehicle_that_signs_is_named_when_the_link_has_no_key():
    gcs_end, vehicle_end = memory_link_pair()
    signer = mavlink.MAVLink(None, 1, 1)
    signer.signing.secret_key, signer.signing.sign_outgoing = bytes(range(32)), True
    signer.signing.link_id, signer.signing.timestamp = 0, 1
    said: list[str] = []
    with Link(gcs_end, heartbeat_hz=0, notify=said.append) as link:
        for _ in range(3):
            vehicle_end.write(signer.heartbeat_encode(2, 3, 0, 0, 4).pack(signer))
        link.wait_vehicle(2)
        time.sleep(0.1)
    assert len(said) == 1 and "vehicle 1 signs its messages and this link has no key" in said[0]


@pytest.mark.parametrize(
    ("url", "role", "expected"),
    [
        ("udp:127.0.0.1:14550", UrlRole.MASTER, "udpin:127.0.0.1:14550"),  # MAVProxy's --master
        ("udp:127.0.0.1:14550", UrlRole.OUT, "udpout:127.0.0.1:14550"),  # MAVProxy's --out
        ("udpin:0.0.0.0:14550", UrlRole.OUT, "udpin:0.0.0.0:14550"),
        ("udpout:127.0.0.1:14550", UrlRole.MASTER, "udpout:127.0.0.1:14550"),
        ("tcp:127.0.0.1:5760", UrlRole.OUT, "tcp:127.0.0.1:5760"),
    ],
)
def test_urls_mean_what_mavproxy_means(url, role, expected):
    assert resolved(url, role) == expected


def test_udp_for_the_simulators_own_end_is_refused_naming_both_ways():
    with pytest.raises(InputError, match=r"udpout:127\.0\.0\.1:9 to send .* udpin:127\.0\.0\.1:9 to wait"):
        resolved("udp:127.0.0.1:9", UrlRole.VEHICLE)
