"""MAVLink FTP when the reply to the open is lost, against ArduCopter SITL and the
simulator: the open is asked again with the same sequence number, the vehicle answers
from its cache (ArduPilot) instead of opening the file twice, and the download completes
byte-exact. Before, each retry took a new number, ArduPilot ran the open again and
refused it (the file was already open): ``open ...: failed``, exit 8."""

from __future__ import annotations

import threading

import pytest

from gcs.ftp import OP_OPEN_RO, FtpClient
from gcs.link import Link
from gcs.mavlink import mavlink
from gcs.mock_links import FaultModel, UdpRelay, message_id
from gcs.sim.config import SimConfig
from gcs.sim.in_process import start_simulated

OP_ACK = 128
PAYLOAD = bytes(range(256)) * 400  # 102 kB: several bursts


class LoseTheOpenReply:
    """A fault that drops the vehicle's first ACK of an OpenFileRO, and counts it."""

    def __init__(self) -> None:
        self.dropped = 0
        self._lock = threading.Lock()

    def __call__(self, packet: bytes) -> bool:
        if message_id(packet) != mavlink.MAVLINK_MSG_ID_FILE_TRANSFER_PROTOCOL or packet[0] != 0xFD:
            return False
        # MAVLink 2: 10 header bytes, then target network/system/component, then the FTP
        # header: seq (2), session, opcode, size, req_opcode
        body = packet[13:]
        if len(body) < 6 or body[3] != OP_ACK or body[5] != OP_OPEN_RO:
            return False
        with self._lock:
            if self.dropped:
                return False
            self.dropped += 1
            return True


def test_a_lost_open_reply_from_arducopter_is_asked_again_and_the_download_completes(sitl_copter, tmp_path):
    (sitl_copter.workdir / "vantage_open_probe.bin").write_bytes(PAYLOAD)
    port = int(sitl_copter.url.rsplit(":", 1)[1])
    lose = LoseTheOpenReply()
    with (
        UdpRelay(
            ("127.0.0.1", port),
            FaultModel(delay_s=0.002),
            FaultModel(delay_s=0.002, drop_if=lose),
            back_sends=True,
        ) as relay,
        Link.open(f"udpout:127.0.0.1:{relay.front_port}") as link,
    ):
        info = link.wait_vehicle(15.0)
        got = FtpClient(link, info.system_id, 1).download(
            str(sitl_copter.workdir / "vantage_open_probe.bin"), tmp_path
        )
    assert lose.dropped == 1
    assert got.read_bytes() == PAYLOAD


@pytest.mark.parametrize("autopilot", ["ardupilot", "px4"])
def test_a_lost_open_reply_from_the_simulator_is_answered_the_same_way(tmp_path, autopilot):
    served = tmp_path / "served"
    served.mkdir()
    (served / "probe.bin").write_bytes(PAYLOAD)
    lose = LoseTheOpenReply()
    config = SimConfig(files_dir=served, autopilot=autopilot)
    with start_simulated(None, config, FaultModel(delay_s=0.001, drop_if=lose)) as s:
        got = s.vehicle.ftp.download("/probe.bin", tmp_path / "got")
        replayed = s.sim.ftp.replayed
    assert lose.dropped == 1
    assert got.read_bytes() == PAYLOAD
    assert replayed >= 1  # the repeated open was answered from the cache, not run again


def _leave_a_session_open(client: FtpClient, remote: str, sessions: int = 1) -> None:
    """What a GCS that died mid-download leaves behind: files opened and never closed."""
    for session in range(sessions):
        r = client.request(OP_OPEN_RO, session=session, data=remote.encode())
        assert r.opcode == OP_ACK


def test_a_session_left_open_on_arducopter_is_reset_and_the_download_completes(sitl_copter, tmp_path):
    remote = str(sitl_copter.workdir / "vantage_stale_probe.bin")
    (sitl_copter.workdir / "vantage_stale_probe.bin").write_bytes(PAYLOAD)
    with Link.open(sitl_copter.url) as link:
        info = link.wait_vehicle(15.0)
        _leave_a_session_open(FtpClient(link, info.system_id, 1), remote)
        client = FtpClient(link, info.system_id, 1)
        got = client.download(remote, tmp_path)  # ArduPilot 4.0.7 had answered "failed"
    assert got.read_bytes() == PAYLOAD and client.sessions_reset == 1


@pytest.mark.parametrize(("autopilot", "left_open"), [("ardupilot", 1), ("px4", 4)])
def test_sessions_left_open_on_the_simulator_are_reset_the_same_way(tmp_path, autopilot, left_open):
    """As ArduPilot the simulator refuses a second open in one session; as PX4 it runs
    out of its sessions: both are cleared by a reset."""
    served = tmp_path / "served"
    served.mkdir()
    (served / "probe.bin").write_bytes(PAYLOAD)
    with start_simulated(None, SimConfig(files_dir=served, autopilot=autopilot)) as s:
        _leave_a_session_open(FtpClient(s.link, 1, 1), "/probe.bin", left_open)
        client = FtpClient(s.link, 1, 1)
        got = client.download("/probe.bin", tmp_path / "got")
    assert got.read_bytes() == PAYLOAD and client.sessions_reset == 1
