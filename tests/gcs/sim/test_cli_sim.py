"""``vantage sim`` as its own process on UDP, as SITL would run: a signed GCS arms it,
several run side by side with their own system ids, and SIGTERM stops it with a summary."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import pytest

from gcs.commands import CommandClient
from gcs.link import Link
from gcs.mock_links import free_udp_port
from gcs.signing import write_signing_key
from gcs.vehicle import Vehicle
from planning.errors import ExitCode
from tests.conftest import REPO
from tests.gcs.sim.conftest import wait_until


def start_sim(*args: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.Popen(
        [sys.executable, "-m", "gcs.cli", "sim", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=REPO,
    )


def stop(proc: subprocess.Popen) -> tuple[str, str]:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
    try:
        return proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.communicate()


def test_two_simulators_with_their_own_ids_and_a_signed_arm(tmp_path):
    key_file = write_signing_key(tmp_path / "key")
    key = bytes.fromhex(key_file.read_text())
    ports = [free_udp_port(), free_udp_port()]
    procs = [
        start_sim(
            "--connect",
            f"udpout:127.0.0.1:{port}",
            "--sysid",
            str(sysid),
            "--map",
            "none",
            "--json",
            "--signing-key",
            str(key_file),
            "--speedup",
            "5",
        )
        for sysid, port in zip((3, 4), ports, strict=True)
    ]
    try:
        for sysid, port in zip((3, 4), ports, strict=True):
            with Link.open(f"udpin:127.0.0.1:{port}", signing_key=key) as link:
                info = link.wait_vehicle(30)
                assert info.system_id == sysid
                vehicle = Vehicle(link, info)
                try:
                    vehicle.set_mode("GUIDED")
                    vehicle.arm()
                    wait_until(lambda v=vehicle: v.state.armed, 5, "the armed heartbeat")
                finally:
                    vehicle.close()
    finally:
        outputs = [stop(p) for p in procs]
    for (out, err), proc in zip(outputs, procs, strict=True):
        assert proc.returncode == ExitCode.CANCELLED, err  # stopped by SIGTERM: 130, as the table says
        summary = json.loads(out)
        assert summary["signing"]["accepted"] >= 2 and summary["crashed"] is None


def test_an_unsigned_gcs_cannot_arm_a_signing_simulator(tmp_path):
    key_file = write_signing_key(tmp_path / "key")
    port = free_udp_port()
    proc = start_sim(
        "--connect", f"udpout:127.0.0.1:{port}", "--map", "none", "--json", "--signing-key", str(key_file)
    )
    try:
        with Link.open(f"udpin:127.0.0.1:{port}") as link:
            info = link.wait_vehicle(30)  # its heartbeats are signed, and readable without a key
            commands = CommandClient(link, info.system_id, info.component_id, timeout_s=0.3, retries=1)
            with pytest.raises(Exception, match="no COMMAND_ACK"):
                commands.arm()
    finally:
        out, _ = stop(proc)
    summary = json.loads(out)
    assert summary["signing"]["unsigned"] >= 2 and summary["signing"]["accepted"] == 0


def test_a_key_file_others_can_read_is_refused(tmp_path):
    key_file = write_signing_key(tmp_path / "key")
    key_file.chmod(0o644)
    proc = start_sim("--map", "none", "--signing-key", str(key_file), "--connect", "udpout:127.0.0.1:9")
    try:
        out, err = proc.communicate(timeout=60)
    finally:
        stop(proc)
    assert proc.returncode == 2
    assert "chmod 600" in err and key_file.read_text().strip() not in out + err
