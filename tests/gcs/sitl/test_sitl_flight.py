"""Flight through ``gcs.vehicle.Vehicle`` on real ArduCopter 4.0.7 SITL.

One SITL per test here, because each flies: set a mode by name, arm (retried while
SITL's pre-arm checks settle, as an operator would), take off, GUIDED position targets
with and without a yaw, the ROI, hold, RTL, a landing at a local point (ArduCopter has no
NAV_LAND_LOCAL: flown over in GUIDED, landed in LAND mode), the telemetry the TUI shows,
the vehicle's reaction to a lost GCS heartbeat, and MAVLink FTP of a file SITL serves.
"""

from __future__ import annotations

import math
import time

import pytest

from gcs.commands import CommandError
from gcs.params import ParamClient
from gcs.vehicle import Vehicle
from planning.geo import wrap_deg
from tests.gcs.sim.conftest import wait_until

TAKEOFF_M = 10.0


def _connect(sitl) -> Vehicle:
    # 1 Hz of heartbeats in SITL's time: at 1 Hz of wall time a loaded machine's gaps of
    # over a second were 5 s to a SITL at speedup 5, its GCS failsafe's timeout
    return Vehicle.connect(sitl.url, wait_s=15.0, stream_hz=2.0, heartbeat_hz=float(sitl.speedup))


def _arm_in_guided(v: Vehicle, timeout_s: float = 60.0) -> int:
    """Arm once SITL's pre-arm checks pass (GPS 3D fix, EKF); how many tries it took."""
    v.set_mode("GUIDED")
    deadline = time.monotonic() + timeout_s
    tries = 0
    while True:
        tries += 1
        try:
            v.arm()
            return tries
        except CommandError:
            if time.monotonic() > deadline:
                raise
            time.sleep(1.0)


def _take_off(v: Vehicle) -> None:
    _arm_in_guided(v)
    v.takeoff(TAKEOFF_M)
    wait_until(lambda: v.state.alt_rel_m > TAKEOFF_M - 0.5, 60, "the climb to 10 m")


def _horizontal_m(v: Vehicle, north_m: float, east_m: float) -> float:
    n, e, _ = v.state.local_ned_m
    return math.hypot(n - north_m, e - east_m)


def test_telemetry_on_a_fresh_link(sitl_copter):
    with _connect(sitl_copter) as v:
        wait_until(lambda: math.isfinite(v.state.battery_v) and v.state.mode, 20, "telemetry")
        st = v.state
        assert st.mode == "STABILIZE" and not st.armed
        assert abs(st.lat_deg - sitl_copter.home[0]) < 1e-4 and abs(st.lon_deg - sitl_copter.home[1]) < 1e-4
        assert math.isfinite(st.heading_deg) and st.battery_v > 10 and 0 <= st.battery_pct <= 100
        assert st.link.heartbeat_age_s < 2.0
        # the link counts what arrives: more than the first few messages, in a while (the
        # telemetry above can be complete after 7 packets on a fast machine)
        first = st.link.packets_received
        wait_until(lambda: v.state.link.packets_received > max(first, 10), 10, "the link counting packets")
        v.telemetry.ping()
        wait_until(lambda: math.isfinite(v.state.link.rtt_s), 10, "a TIMESYNC round trip")
        assert v.autopilot == "ardupilot"


def test_guided_flight_roi_hold_rtl_and_landing_at_a_local_point(fresh_sitl_copter):
    with _connect(fresh_sitl_copter) as v:
        _take_off(v)
        assert v.state.mode == "GUIDED" and v.state.armed

        v.goto_local(20.0, 10.0, -TAKEOFF_M)
        wait_until(lambda: _horizontal_m(v, 20, 10) < 1.0, 60, "the GUIDED target (20, 10)")

        def facing_east():
            v.goto_local(20.0, 10.0, -TAKEOFF_M, yaw_deg=90.0)
            return abs(wrap_deg(v.state.heading_deg - 90)) < 3

        wait_until(facing_east, 30, "the yaw of 90 deg", poll_s=0.5)
        assert _horizontal_m(v, 20, 10) < 1.5

        assert v.set_roi(1.2870, 103.8550, 20.0).result_name == "MAV_RESULT_ACCEPTED"
        v.hold()  # BRAKE: ArduCopter's LOITER would sink on SITL's resting throttle stick
        wait_until(lambda: v.state.mode == "BRAKE", 10, "BRAKE")
        held_at = v.state.alt_rel_m
        time.sleep(1.0)  # 5 s of SITL's time
        assert abs(v.state.alt_rel_m - held_at) < 0.5
        v.return_to_launch()
        wait_until(lambda: v.state.mode == "RTL", 10, "RTL")
        wait_until(lambda: _horizontal_m(v, 0, 0) < 3.0, 90, "the return over home")

        v.land_local(5.0, -5.0)  # flown over in GUIDED, then LAND
        wait_until(lambda: v.state.mode == "LAND", 10, "LAND mode")
        wait_until(lambda: not v.state.armed, 120, "touchdown and disarm")
        assert _horizontal_m(v, 5.0, -5.0) < 1.0
        assert v.state.alt_rel_m < 0.5


def test_gcs_heartbeat_loss_triggers_the_autopilots_failsafe(fresh_sitl_copter):
    with _connect(fresh_sitl_copter) as v:
        params = ParamClient(v.link, v.info)
        assert params.set("FS_GCS_ENABLE", 1) == 1  # 1: RTL on GCS heartbeat loss
        _take_off(v)
        time.sleep(1.0)
        assert v.state.mode == "GUIDED"  # hovering, nothing commanded after the take-off
        v.link.pause_heartbeat()
        # FS_GCS_TIMEOUT is 5 s of SITL time (1 s of wall time at speedup 5)
        wait_until(lambda: v.state.mode == "RTL", 30, "the GCS failsafe's RTL")
        v.link.pause_heartbeat(False)


def test_ftp_lists_and_downloads_a_file_sitl_serves(sitl_copter, tmp_path):
    payload = bytes(range(256)) * 700  # 179 kB, several bursts
    (sitl_copter.workdir / "vantage_probe.bin").write_bytes(payload)
    with _connect(sitl_copter) as v:
        # ArduPilot SITL serves the host's file system from its root
        names = {e.name for e in v.ftp.list_dir(str(sitl_copter.workdir))}
        assert "vantage_probe.bin" in names
        got = v.ftp.download(str(sitl_copter.workdir / "vantage_probe.bin"), tmp_path)
        assert got.read_bytes() == payload


def test_a_command_to_a_dead_autopilot_is_a_clear_error(fresh_sitl_copter):
    with _connect(fresh_sitl_copter) as v:
        v.commands.timeout_s, v.commands.retries = 0.3, 1
        fresh_sitl_copter.stop()
        with pytest.raises(CommandError, match="no COMMAND_ACK"):
            v.set_mode("GUIDED")


def test_a_refusal_carries_the_autopilots_own_reason(sitl_copter):
    """ArduCopter answers a bare MAV_RESULT_FAILED; its reason comes as a STATUSTEXT beside it."""
    with _connect(sitl_copter) as v:
        v.set_mode("LAND")
        try:
            with pytest.raises(CommandError) as refused:
                v.arm()
        finally:
            v.set_mode("STABILIZE")
    assert refused.value.reason == "PreArm: Mode not armable"
    assert "MAV_RESULT_FAILED (the vehicle: PreArm: Mode not armable)" in str(refused.value)
