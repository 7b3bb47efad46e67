"""``vantage sitl-rig`` ends on SIGINT or SIGTERM to its PID within 2 s and stops what it
started (ArduCopter SITL and the LiDAR payload), even when started the way a shell starts
a background job: with SIGINT ignored, which is how ``kill -INT PID`` once did nothing."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from tests.conftest import DATA, REPO, require_sitl


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_the_rig_ends_within_two_seconds_and_leaves_nothing(signum):
    require_sitl("copter")
    rig = subprocess.Popen(
        [sys.executable, "-m", "gcs.cli", "sitl-rig", str(DATA / "procedures" / "parliament_house.toml")],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),  # as `cmd &` in a script
    )
    started: list[int] = []
    try:
        lines = []
        for line in rig.stdout:
            lines.append(line)
            if line.startswith("ready:"):
                break
        assert any(line.startswith("ready:") for line in lines), "".join(lines)
        started = _children(rig.pid)
        assert len(started) == 2  # SITL and the payload
        t0 = time.monotonic()
        rig.send_signal(signum)
        rig.wait(timeout=10)
        took_s = time.monotonic() - t0
        rest = rig.stdout.read()
    finally:
        if rig.poll() is None:
            rig.kill()
            rig.wait()
        for pid in started:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
    assert took_s < 2.0, rest
    assert "stopping SITL and the payload" in rest and rig.returncode == 0
    assert not any(_alive(pid) for pid in started)
