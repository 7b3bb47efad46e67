"""MAVLink FTP client against MAVSDK's FtpServer (an independent implementation), directly
and through a lossy relay; and the guard that keeps remote names inside the download
directory."""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from gcs.ftp import FtpCancelled, FtpClient, FtpError, decode, encode, ftp_crc32, safe_local_name
from gcs.link import Link
from gcs.mock_links import FaultModel, UdpRelay

DATA_1MB = np.random.default_rng(7).bytes(1_000_000)


@pytest.fixture
def ftp_vehicle(tmp_path):
    from mavsdk.plugins.ftp_server import FtpServer

    from tests.mavsdk_peers import MavsdkVehicle

    root = tmp_path / "vehicle"
    (root / "scans").mkdir(parents=True)
    (root / "scans" / "scan_0001.ply").write_bytes(DATA_1MB)
    (root / "note.txt").write_bytes(b"hello world")
    vehicle = MavsdkVehicle()
    server = FtpServer(vehicle.mavsdk.server_component())
    server.set_root_dir(str(root))
    yield vehicle
    vehicle.close()


def test_payload_round_trip_and_crc():
    r = decode(encode(513, 3, 5, offset=4780, data=b"abc"))
    assert (r.seq, r.session, r.opcode, r.size, r.offset, r.data) == (513, 3, 5, 3, 4780, b"abc")
    assert ftp_crc32(b"hello world") == 0x66CDA069  # what PX4, ArduPilot and MAVSDK report


def test_list_download_and_crc_against_mavsdk(ftp_vehicle, tmp_path):
    with Link.open(f"udpout:127.0.0.1:{ftp_vehicle.port}") as link:
        link.wait_vehicle(10)
        ftp = FtpClient(link)
        names = {e.name: e for e in ftp.list_dir("/")}
        assert names["note.txt"].size == 11 and names["scans"].is_dir
        assert [e.name for e in ftp.list_dir("/scans")] == ["scan_0001.ply"]
        seen = []
        out = ftp.download("/scans/scan_0001.ply", tmp_path / "dl", progress=lambda d, t: seen.append((d, t)))
        assert out == tmp_path / "dl" / "scan_0001.ply" and out.read_bytes() == DATA_1MB
        # a download is flight data: the owner's alone, in a folder made the owner's
        assert out.stat().st_mode & 0o777 == 0o600 and out.parent.stat().st_mode & 0o777 == 0o700
        assert seen[-1] == (len(DATA_1MB), len(DATA_1MB))
        assert ftp.download("/note.txt", tmp_path / "dl").read_bytes() == b"hello world"
        with pytest.raises(FtpError, match=r"not found|fail"):
            ftp.download("/nope.bin", tmp_path / "dl")


def test_download_through_ten_percent_loss_is_byte_identical(ftp_vehicle, tmp_path):
    faults = FaultModel(drop=0.10, delay_s=0.01, seed=11)
    with (
        UdpRelay(("127.0.0.1", ftp_vehicle.port), faults) as relay,
        Link.open(f"udpout:127.0.0.1:{relay.front_port}") as link,
    ):
        link.wait_vehicle(10)
        out = FtpClient(link).download("/scans/scan_0001.ply", tmp_path / "dl")
        assert out.read_bytes() == DATA_1MB


def test_progress_runs_through_the_stalls_of_a_lossy_download(ftp_vehicle, tmp_path):
    """A procedure's watch rides on the progress callback (a pilot's take-over, a crash):
    through 10 % loss each lost reply stalls a read for its timeout, and progress must
    still come every 0.2 s or so of waiting (it had come once per pass over the gaps, up to
    a second apart)."""
    import time

    faults = FaultModel(drop=0.10, delay_s=0.01, seed=12)
    with (
        UdpRelay(("127.0.0.1", ftp_vehicle.port), faults) as relay,
        Link.open(f"udpout:127.0.0.1:{relay.front_port}") as link,
    ):
        link.wait_vehicle(10)
        calls = [time.monotonic()]
        out = FtpClient(link).download(
            "/scans/scan_0001.ply", tmp_path / "dl", progress=lambda d, t: calls.append(time.monotonic())
        )
        assert out.read_bytes() == DATA_1MB
        gaps = np.diff(calls)
        assert len(gaps) > 10 and gaps.max() < 0.5, (len(gaps), gaps.max())


def test_cancel_keeps_a_part_file_and_resume_finishes(ftp_vehicle, tmp_path):
    with Link.open(f"udpout:127.0.0.1:{ftp_vehicle.port}") as link:
        link.wait_vehicle(10)
        ftp = FtpClient(link)
        stop = threading.Event()

        def progress(done, total):
            if done > total // 3:
                stop.set()

        with pytest.raises(FtpCancelled):
            ftp.download("/scans/scan_0001.ply", tmp_path / "dl", progress=progress, cancel=stop)
        part = tmp_path / "dl" / "scan_0001.ply.part"
        assert 0 < part.stat().st_size < len(DATA_1MB)
        out = ftp.download("/scans/scan_0001.ply", tmp_path / "dl")
        assert out.read_bytes() == DATA_1MB and not part.exists()


@pytest.mark.parametrize(
    "remote",
    ["../../etc/passwd", "/abs/path/x.ply", "..", "scan\x00.ply", "a/b/../../../c", "C:\\windows\\x.ply", ""],
)
def test_remote_names_cannot_leave_the_download_directory(remote, tmp_path):
    name = safe_local_name(remote)
    target = (tmp_path / name).resolve()
    assert target.parent == tmp_path.resolve() and name not in ("", ".", "..")


@given(st.text(max_size=60))
def test_any_remote_name_stays_inside(remote):
    name = safe_local_name(remote)
    assert "/" not in name and "\\" not in name and not name.startswith(".") and name
    assert Path("/dl", name).resolve().parent == Path("/dl").resolve()


def test_vantage_ftp_ls_and_get(ftp_vehicle, tmp_path, capsys):
    import json

    from gcs.cli import main

    url = f"udpout:127.0.0.1:{ftp_vehicle.port}"
    assert main(["ftp", "ls", "/", "--connect", url, "--json"]) == 0
    listing = json.loads(capsys.readouterr().out)
    assert {"name": "note.txt", "dir": False, "size": 11} in listing
    assert main(["ftp", "get", "/note.txt", "--dir", str(tmp_path), "--connect", url, "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert (
        Path(got["local"]) == tmp_path / "note.txt" and (tmp_path / "note.txt").read_bytes() == b"hello world"
    )
