"""`vantage demo` and `vantage run` as a user runs them: the demo perches within 0.3 m of
the zone although the simulated copter's own frame drifted, and uploads two coverage
missions; `vantage run` flies a procedure file against a simulator on UDP, and without
--yes and without a terminal it never descends."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gcs.cli import main
from gcs.link import open_connection
from gcs.mock_links import free_udp_port
from gcs.sim.config import SimConfig
from gcs.sim.vehicle import SimVehicle
from missions.procedures.procedure_file import load_procedure
from tests.conftest import DATA, REPO
from tests.gcs.sim.conftest import wait_until

PROCEDURE = DATA / "procedures" / "parliament_house.toml"


def test_demo_perches_within_30_cm_and_uploads_two_coverage_missions(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["landed_error_m"] < 0.3
    perch = out["perch_and_stare"]
    assert perch["outcome"] == "perching" and perch["landed_on_roof"]
    assert perch["drift"]["offset_m"] > 2.0 and abs(perch["drift"]["yaw_deg"]) > 2.0
    assert out["match"]["accepted"] and out["zone"]["feasible"]
    cover = out["coverage"]
    assert cover["coverage_fraction"] > 0.9 and len(cover["uavs"]) == 2
    assert len(cover["uploads"]) == 4 and all(u["verified"] for u in cover["uploads"])
    for name in ("demo.json", "procedure.json", "perch.png", "landing.png", "coverage.png"):
        assert (tmp_path / name).stat().st_size > 0


def simulator(singapore, gps_denied=True):
    spec = load_procedure(PROCEDURE)
    home = spec.home_map_m(singapore)
    port = free_udp_port()
    conn = open_connection(f"udpout:127.0.0.1:{port}", system_id=1, component_id=1)
    cfg = SimConfig(speedup=30.0, gps_denied=gps_denied, home_map_m=(float(home[0]), float(home[1])))
    return SimVehicle(conn, singapore, cfg).start(), port


def test_run_flies_the_procedure_file_over_udp(singapore, tmp_path, capsys):
    sim, port = simulator(singapore)
    try:
        code = main(["run", str(PROCEDURE), "--connect", f"udpin:127.0.0.1:{port}", "--yes", "--json",
                     "--out-dir", str(tmp_path)])  # fmt: skip
    finally:
        sim.stop()
    out = json.loads(capsys.readouterr().out)
    assert code == 0, out["reason"]
    assert out["outcome"] == "perching" and out["landed_map_m"] is not None
    states = [t["state"] for t in out["log"]]
    assert states[0] == "planning" and "approval" in states and states[-2] == "perching"
    assert (tmp_path / "procedure.json").exists() and (tmp_path / "landing.png").exists()
    # flight data is its owner's alone: the record, the scans downloaded, the tlog
    scans = list((tmp_path / "scans").rglob("*"))
    assert {p.stat().st_mode & 0o777 for p in scans if p.is_file()} == {0o600}
    assert {p.stat().st_mode & 0o777 for p in [tmp_path / "scans", *scans] if p.is_dir()} == {0o700}
    assert (tmp_path / "procedure.json").stat().st_mode & 0o777 == 0o600
    assert Path(out["files"]["tlog"]).stat().st_mode & 0o777 == 0o600
    # the session's telemetry log is named in the result and holds the flight, both ways
    from gcs.mavlink import mavutil

    record = json.loads((tmp_path / "procedure.json").read_text())
    assert record["tlog"] == out["files"]["tlog"]
    log = mavutil.mavlink_connection(record["tlog"])
    kinds = set()
    while (m := log.recv_match()) is not None:
        kinds.add(m.get_type())
    assert {"MISSION_COUNT", "COMMAND_LONG", "SET_POSITION_TARGET_LOCAL_NED"} <= kinds  # ours
    assert {"HEARTBEAT", "MISSION_ACK", "COMMAND_ACK", "LOCAL_POSITION_NED", "CAMERA_IMAGE_CAPTURED"} <= kinds


def test_run_without_yes_and_without_a_terminal_does_not_descend(singapore, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("sys.stdin.isatty", lambda: False)
    sim, port = simulator(singapore, gps_denied=False)
    try:
        code = main(
            ["run", str(PROCEDURE), "--connect", f"udpin:127.0.0.1:{port}", "--out-dir", str(tmp_path)]
        )
        assert sim.armed and not sim.kin.on_ground  # holding over the perch
        assert sim.mode.name == "BRAKE"  # ArduCopter's hold that ignores the (untouched) sticks
    finally:
        sim.stop()
    captured = capsys.readouterr()
    assert code == 130 and "ABORTED" in captured.out and "not descending" in captured.err


@pytest.mark.parametrize(
    ("signum", "when"),
    [(signal.SIGINT, "approach"), (signal.SIGINT, "scanning"), (signal.SIGTERM, "descending")],
)
def test_an_interrupted_run_holds_and_writes_its_result(singapore, tmp_path, signum, when):
    """Ctrl-C (SIGINT) or SIGTERM in the approach, the scan or the descent: the copter is
    told to hold, procedure.json is written, and the exit code says it was aborted."""
    sim, port = simulator(singapore, gps_denied=False)
    cmd = [sys.executable, "-m", "gcs.cli", "run", str(PROCEDURE), "--connect", f"udpin:127.0.0.1:{port}",
           "--yes", "--out-dir", str(tmp_path)]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO)
    try:
        seen = []
        for line in proc.stdout:
            seen.append(line)
            if f" {when} " in line:
                break
        assert any(f" {when} " in s for s in seen), "".join(seen)
        time.sleep(0.3)
        proc.send_signal(signum)
        out, err = proc.communicate(timeout=60)
        assert proc.returncode == 130, out + err
        assert "Traceback" not in err
        result = json.loads((tmp_path / "procedure.json").read_text())
        assert result["outcome"] == "aborted" and "interrupted" in result["reason"]
        assert [t["state"] for t in result["log"]][-2:] == ["hold", "done"]
        wait_until(lambda: sim.mode.name == "BRAKE", 5, "the commanded hold (BRAKE on ArduCopter)")
        assert sim.armed and not sim.kin.on_ground
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        sim.stop()
