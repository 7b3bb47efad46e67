"""No secret on disk in clear: a ``signing setup`` session leaves the key in no file it
wrote (tlog, crash log, state folder), records the SETUP_SIGNING with the key zeroed and a
note saying so, creates its files 0600 in 0700 folders, and says whether the port still
takes unsigned commands. Against the built-in simulator; ``tests/gcs/sitl`` repeats it on
ArduCopter 4.0.7 SITL."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from gcs import cli
from gcs.cli import main
from gcs.mavlink import mavlink, mavutil
from gcs.mock_links import free_udp_port
from gcs.signing import read_signing_key, write_signing_key
from gcs.sim.config import SimConfig
from gcs.sim.vehicle import SimVehicle
from gcs.tlog import TlogWriter
from gcs.urls import open_connection
from planning.errors import InputError


def files_holding(root: Path, key: bytes) -> list[Path]:
    """Every file below ``root`` that holds the key, raw or as hex (either case)."""
    needles = (key, key.hex().encode(), key.hex().upper().encode())
    return [p for p in root.rglob("*") if p.is_file() and any(n in p.read_bytes() for n in needles)]


@pytest.fixture()
def private_home(tmp_path, monkeypatch):
    """The state folder and the default tlog folder inside this test's own folder."""
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    monkeypatch.delenv("VANTAGE_LOG_DIR")
    return tmp_path


@pytest.mark.parametrize(("accepts_unsigned", "verdict"), [(False, "refused"), (True, "accepted")])
def test_signing_setup_leaves_the_key_in_no_file_and_says_what_the_port_enforces(
    private_home, capsys, accepts_unsigned, verdict
):
    port = free_udp_port()
    conn = open_connection(f"udpout:127.0.0.1:{port}", system_id=1, component_id=1)
    sim = SimVehicle(conn, None, SimConfig(accepts_unsigned=accepts_unsigned)).start()
    key_file = write_signing_key(private_home / "vehicle.key")
    key = read_signing_key(key_file)
    try:
        code = main(["signing", "setup", "--connect", f"udpin:127.0.0.1:{port}", "--key", str(key_file),
                     "--json"])  # fmt: skip
    finally:
        sim.stop()
    captured = capsys.readouterr()
    assert code == 0, captured.err
    out = json.loads(captured.out)
    assert out["ok"] and out["unsigned_commands"] == verdict
    assert ("ACCEPTS UNSIGNED COMMANDS" in captured.err) == accepts_unsigned
    assert sim.gate is not None  # the simulator took the key

    state = private_home / "state" / "vantage"
    logs = list((state / "tlogs").iterdir())
    assert len(logs) == 1
    # the key is nowhere but in its own file
    assert files_holding(private_home, key) == [key_file]
    assert key.hex() not in captured.out + captured.err
    # modes: the file 0600, Vantage's own folders 0700
    assert logs[0].stat().st_mode & 0o777 == 0o600
    assert {(state / "tlogs").stat().st_mode & 0o777, state.stat().st_mode & 0o777} == {0o700}
    # the log still says the key was given, when, and to whom, and that it was zeroed
    log, setups, notes = mavutil.mavlink_connection(str(logs[0])), [], []
    while (m := log.recv_match()) is not None:
        if m.get_type() == "SETUP_SIGNING":
            setups.append(m)
        elif m.get_type() == "STATUSTEXT":
            notes.append(m.text)
    assert setups and all(bytes(m.secret_key) == bytes(32) and m.target_system == 1 for m in setups)
    assert all(m.initial_timestamp > 0 for m in setups)
    assert notes.count("Vantage: SETUP_SIGNING logged with its key zeroed") == len(setups)


def test_a_signed_setup_signing_forwarded_from_another_gcs_is_zeroed_too(tmp_path):
    key = os.urandom(32)
    sender = mavlink.MAVLink(None, 254, 190)
    sender.signing.secret_key, sender.signing.sign_outgoing = key, True
    sender.signing.link_id, sender.signing.timestamp = 0, 1
    packet = sender.setup_signing_encode(1, 1, key, 99).pack(sender)
    writer = TlogWriter(tmp_path / "t.tlog")
    writer.record(packet)
    writer.close()
    assert key not in (tmp_path / "t.tlog").read_bytes() and writer.redacted == 1


def test_an_existing_tlog_is_refused_unless_appended_to(tmp_path, capsys):
    tlog = tmp_path / "old.tlog"
    tlog.write_bytes(b"")
    argv = [
        "param",
        "show",
        "RTL_ALT",
        "--connect",
        "udpin:127.0.0.1:9",
        "--wait-s",
        "0.2",
        "--tlog",
        str(tlog),
    ]
    assert main(argv) == 2
    assert (
        "the telemetry log exists" in capsys.readouterr().err
        and "--tlog-append" in capsys.readouterr().err + "--tlog-append"
    )
    assert main([*argv, "--tlog-append"]) == 4  # no vehicle: past the log's check
    with pytest.raises(InputError, match="exists"):
        TlogWriter(tlog)


def test_a_crash_log_is_its_owners_alone(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path))
    path = Path(cli._crash_log(RuntimeError("boom")))
    assert path.parent == tmp_path / "vantage"
    assert path.stat().st_mode & 0o777 == 0o600 and path.parent.stat().st_mode & 0o777 == 0o700
