"""The plugin's promises: a test that fails mid-flight still leaves nothing running, a
timed-out wait names what it waited for and the last state, and ``vantage_sitl`` skips
with the reason where no SITL is found. Each runs as a user's pytest session would, in a
process of its own."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap


def run_pytest(folder, source: str, **env) -> subprocess.CompletedProcess:
    (folder / "test_user.py").write_text(textwrap.dedent(source))
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", "test_user.py"],
        cwd=folder,
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, **env},
    )


def test_a_test_failing_mid_flight_leaves_nothing_running_and_a_wait_names_its_state(tmp_path):
    run = run_pytest(
        tmp_path,
        """
        import socket, threading
        BEFORE = {t.ident for t in threading.enumerate()}
        PORTS = []

        def test_fails_in_the_air(vantage_sim, wait_until):
            s = vantage_sim()
            PORTS.append(int(s.url.rsplit(":", 1)[1]))
            s.vehicle.set_mode("GUIDED")
            s.vehicle.arm()
            s.vehicle.takeoff(10.0)
            wait_until(lambda: s.vehicle.state.alt_rel_m > 5, 30, "the climb")
            wait_until(lambda: False, 0.5, "a landing that never comes", s.vehicle)

        def test_nothing_is_left():
            left = [t.name for t in threading.enumerate() if t.ident not in BEFORE and t.is_alive()]
            assert not left, left
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
                probe.bind(("127.0.0.1", PORTS[0]))  # the simulator's port is free again
        """,
    )
    assert "1 failed, 1 passed" in run.stdout, run.stdout[-3000:]
    said = "timed out after 0.5 s waiting for a landing that never comes; last state: mode "
    assert said in run.stdout and "in_air, local N" in run.stdout


def test_vantage_sitl_skips_with_the_reason_where_no_sitl_is_found(tmp_path):
    run = run_pytest(
        tmp_path,
        """
        def test_on_sitl(vantage_sitl):
            vantage_sitl("plane")
        """,
        VANTAGE_SITL_DIR=str(tmp_path / "nowhere"),
    )
    assert "1 skipped" in run.stdout, run.stdout[-2000:]
    assert "no ArduPilot SITL" in run.stdout and "VANTAGE_SITL_DIR" in run.stdout
