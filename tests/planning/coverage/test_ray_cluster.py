"""``--ray-address``: a tiled plan joins a Ray cluster that is already running (a head
started here with ``ray start --block`` on free ports, stopped by this test with its
whole process group), and leaves it running when the plan ends."""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from tests.conftest import DATA

ray = pytest.importorskip("ray", reason="Ray is vantage[cluster]'s; the README's test command installs it")
pytestmark = pytest.mark.xdist_group("ray")  # never beside the other Ray runtime's tests

RAY = Path(sys.executable).with_name("ray")
SCENARIO = str(DATA / "scenarios" / "thesis_20m.toml")


def _plan(*options: str) -> int:
    from gcs.cli import main

    return main(["plan", "coverage", "--scenario", SCENARIO, *options])


def _free_tcp_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture()
def head(monkeypatch):
    """A one-node cluster of 2 CPUs, every port it listens on picked free. Ray 2.5x and
    later refuse to start a cluster without an authentication token (RAY_AUTH_MODE=token
    is their default): the head and this process, its client, share a fresh one, as the
    nodes of a real cluster would."""
    token = secrets.token_hex(32)
    monkeypatch.setenv("RAY_AUTH_TOKEN", token)
    port = _free_tcp_port()
    ports = {
        "--port": port,
        "--object-manager-port": _free_tcp_port(),
        "--node-manager-port": _free_tcp_port(),
        "--dashboard-agent-listen-port": _free_tcp_port(),
        "--dashboard-agent-grpc-port": _free_tcp_port(),
        "--runtime-env-agent-port": _free_tcp_port(),
        "--metrics-export-port": _free_tcp_port(),
    }
    args = [str(RAY), "start", "--head", "--block", "--num-cpus=2", "--include-dashboard=false"]
    temp = tempfile.mkdtemp(prefix="ray-", dir="/tmp")  # short: Ray's socket paths stay under 108 characters
    args += ["--disable-usage-stats", "--node-ip-address=127.0.0.1", f"--temp-dir={temp}"]
    args += [f"{k}={v}" for k, v in ports.items()]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    address = f"127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if proc.poll() is not None:
                pytest.fail(f"ray start exited {proc.returncode}: {proc.stdout.read().decode()[-2000:]}")
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", port)) == 0:
                    break
            time.sleep(0.2)
        else:
            pytest.fail("the Ray head never listened")
        yield address
    finally:
        # Ctrl-C is how `ray start --block` is meant to end: it stops what it started;
        # whatever outlives that goes with the process group
        proc.send_signal(signal.SIGINT)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=20)
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        proc.stdout.close()
        shutil.rmtree(temp, ignore_errors=True)


def test_a_plan_joins_a_running_cluster_by_address_and_leaves_it_running(head):
    # a process of its own, as a user's would be: Ray keeps the first auth token it reads
    # for the life of a process, and the local runtimes of the other tests have their own
    argv = [sys.executable, "-m", "gcs.cli", "plan", "coverage", "--scenario", SCENARIO]
    argv += ["--ray-address", head, "--tile-m", "10", "--json"]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=300, env=os.environ.copy())
    assert done.returncode == 0, done.stderr[-2000:]
    out = json.loads(done.stdout)
    assert len(out["tiles"]) == 4
    assert "4 tiles on 2 workers" in out["notes"]["tiles"]  # the cluster's CPUs, none asked for
    host, port = head.rsplit(":", 1)  # the plan disconnected, and the cluster is still there
    with socket.socket() as s:
        assert s.connect_ex((host, int(port))) == 0


def test_an_address_with_no_cluster_is_one_line_naming_it(capsys):
    port = _free_tcp_port()
    code = _plan("--ray-address", f"127.0.0.1:{port}")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err[-1].startswith(f"vantage: error: could not start or join the Ray cluster at 127.0.0.1:{port}")


def test_a_tile_size_without_workers_is_refused_before_any_work(capsys):
    code = _plan("--tile-m", "50")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0] == (
        "vantage: error: --tile-m is for a plan in tiles on Ray: give --workers N or --ray-address ADDR too"
    )
    code = _plan("--sky-budget-gb", "2")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith(
        "vantage: error: --sky-budget-gb is for a plan in tiles on Ray: give --workers N"
    )
