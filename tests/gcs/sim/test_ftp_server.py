"""The simulator's FTP server, with the GCS's client over lossy memory links, in both
autopilots' burst conventions; and the guard that keeps requests inside its directory."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.ftp import OP_LIST, OP_NAK, OP_OPEN_RO, FtpClient, FtpError, decode, encode
from gcs.link import Link
from gcs.mock_links import FaultModel, memory_link_pair
from gcs.sim.config import SimConfig
from gcs.sim.vehicle import SimVehicle

DATA = np.random.default_rng(11).bytes(300_000)


@pytest.fixture
def served(tmp_path):
    root = tmp_path / "vehicle"
    (root / "scans").mkdir(parents=True)
    (root / "scans" / "scan_0001.ply").write_bytes(DATA)
    (tmp_path / "secret.txt").write_text("not for the GCS")
    return root


def session(root, conventions, faults):
    gcs_end, vehicle_end = memory_link_pair(faults)
    cfg = SimConfig(autopilot=conventions, files_dir=root, ftp_bytes_per_s=2_000_000)
    sim = SimVehicle(vehicle_end, None, cfg).start()
    link = Link(gcs_end)
    link.wait_vehicle(5)
    return sim, link


@pytest.mark.parametrize("conventions", ["ardupilot", "px4"])
def test_download_through_ten_percent_loss_is_byte_identical(served, tmp_path, conventions):
    sim, link = session(served, conventions, FaultModel(drop=0.10, delay_s=0.002, seed=5))
    try:
        ftp = FtpClient(link)
        assert [e.name for e in ftp.list_dir("/scans")] == ["scan_0001.ply"]
        out = ftp.download("/scans/scan_0001.ply", tmp_path / "dl")
        assert out.read_bytes() == DATA
        assert ftp.crc32("/scans/scan_0001.ply") == ftp.crc32("scans/scan_0001.ply")
    finally:
        link.close()
        sim.stop()


def test_requests_cannot_leave_the_served_directory(served, tmp_path):
    sim, link = session(served, "ardupilot", FaultModel())
    try:
        ftp = FtpClient(link, retries=2)
        for path in ("/../secret.txt", "../secret.txt", "scans/../../secret.txt"):
            with pytest.raises(FtpError, match="not found"):
                ftp.download(path, tmp_path / "dl")
        with pytest.raises(FtpError, match="not found"):
            ftp.list_dir("/..")
        with pytest.raises(FtpError, match="protected"):
            ftp._ok(ftp.request(6, data=b"/scans/new.bin"), "create")  # CreateFile: read-only server
        assert not (tmp_path / "dl" / "secret.txt").exists()
    finally:
        link.close()
        sim.stop()


def test_a_repeated_request_gets_the_same_reply(served):
    """The spec's duplicate rule: a resent request (same seq) is answered again, not redone."""
    gcs_end, vehicle_end = memory_link_pair()
    sim = SimVehicle(vehicle_end, None, SimConfig(files_dir=served)).start()
    link = Link(gcs_end)
    try:
        link.wait_vehicle(5)
        sub = link.subscribe({"FILE_TRANSFER_PROTOCOL"})
        open_ro = encode(40, 0, OP_OPEN_RO, data=b"/scans/scan_0001.ply")
        replies = []
        for _ in range(2):
            link.send(link.mav.file_transfer_protocol_encode(0, 1, 1, open_ro))
            replies.append(decode(sub.get(2.0).payload))
        assert replies[0] == replies[1] and replies[0].seq == 41
        assert len(sim.ftp.sessions) == 1  # opened once, not twice
        link.send(link.mav.file_transfer_protocol_encode(0, 1, 1, encode(42, 0, OP_LIST, 99, b"/scans")))
        assert decode(sub.get(2.0).payload).opcode == OP_NAK  # listing past its end: EOF
    finally:
        link.close()
        sim.stop()


@pytest.mark.parametrize("conventions", ["ardupilot", "px4"])
def test_a_failed_get_does_not_spoil_the_next_ones(served, tmp_path, conventions):
    """A missing file's NAK was once replayed to every later open whose first seq repeated
    the old one, so one failed get made every download after it 'file not found'."""
    sim, link = session(served, conventions, FaultModel(delay_s=0.001))
    try:
        for _ in range(3):
            with pytest.raises(FtpError, match=r"open /scans/missing\.ply"):
                FtpClient(link).download("/scans/missing.ply", tmp_path)
            fresh = FtpClient(link)  # a new client starts its numbering again, as a new GCS does
            assert fresh.download("/scans/scan_0001.ply", tmp_path).read_bytes() == DATA
    finally:
        link.close()
        sim.stop()


def test_ardupilot_sessions_are_the_ones_the_request_names(served):
    sim, link = session(served, "ardupilot", FaultModel())
    try:
        ftp = FtpClient(link)
        r = ftp.request(OP_OPEN_RO, session=3, data=b"/scans/scan_0001.ply")
        assert r.session == 3 and r.opcode != OP_NAK
        again = ftp.request(OP_OPEN_RO, session=3, data=b"/scans/scan_0001.ply")
        assert again.opcode == OP_NAK  # one open file a session, as ArduPilot answers
    finally:
        link.close()
        sim.stop()
