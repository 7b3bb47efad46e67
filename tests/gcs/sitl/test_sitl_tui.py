"""The operator's TUI on real ArduCopter 4.0.7 SITL (the LiDAR payload riding along, speed-up
5), driven by key presses as an operator would: perch-and-stare flown end to end and its
record written; a busy UI (a coverage plan running) keeping the GCS heartbeats at their
set rate, timed where the vehicle receives them; a link cut mid-flight shown as a banner
within 2 s. Each test has its own rig, stopped by the test."""

from __future__ import annotations

import asyncio
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from gcs.tui.app import VantageApp
from gcs.tui.landing_pane import LandingPane
from gcs.tui.link_banner import LinkBanner
from gcs.tui.link_inbox import LinkInbox
from gcs.tui.map_canvas import MapCanvas
from gcs.tui.modals import ApprovalScreen, ConfirmScreen
from gcs.tui.plan_pane import PlanPane
from gcs.tui.vehicle_tab import ConnectedVehicle
from gcs.vehicle import Vehicle
from missions.procedures.procedure_file import load_procedure
from missions.procedures.stage_budget import BUDGETS
from missions.procedures.state import Outcome, State
from planning.city.load import load_city
from tests.conftest import require_sitl
from tests.gcs.tui.test_tui import SIZE, until

REPO = Path(__file__).resolve().parents[3]
PROCEDURE = "data/procedures/parliament_house.toml"
SPEC = load_procedure(PROCEDURE)
HEARTBEAT_HZ = 5.0  # the rig's hint: 1 Hz of SITL's own time at speed-up 5


@pytest.fixture()
def rig():
    from gcs.payload.rig import SitlRig

    require_sitl("copter")
    with SitlRig.start(PROCEDURE) as r:
        yield r
        r.check_alive()


@pytest.fixture(scope="module")
def city():
    return load_city(SPEC.map_path)


def _connect(url: str, inbox: LinkInbox) -> ConnectedVehicle:
    """As ``vantage tui --connect URL --heartbeat-hz 5`` opens it."""
    return ConnectedVehicle(Vehicle.connect(url, wait_s=15.0, heartbeat_hz=HEARTBEAT_HZ, notify=inbox))


async def _answer(pilot, app, key: str = "y") -> None:
    await until(pilot, lambda: isinstance(app.screen, ConfirmScreen), 5, "the question")
    await pilot.press(key)


def test_a_tui_session_flies_perch_and_stare_on_sitl_and_keeps_its_record(rig, city, tmp_path):
    inbox = LinkInbox()
    session = _connect(rig.url, inbox)

    async def go():
        app = VantageApp(city, SPEC, session, out_dir=tmp_path, link_inbox=inbox)
        async with app.run_test(size=SIZE) as pilot:
            pane = app.query_one(LandingPane)
            await until(pilot, lambda: session.vehicle.failsafe is not None, 20, "the failsafe read")
            await pilot.press("l", "r")
            await _answer(pilot, app)
            await until(
                pilot,
                lambda: isinstance(app.screen, ApprovalScreen) and app.screen.query("#approval-verdict"),
                180,
                "the approval window",
            )
            assert session.vehicle.state.armed and session.vehicle.state.alt_rel_m > 10  # waiting aloft
            await pilot.press("a")
            await until(pilot, lambda: pane.result is not None, 180, "the procedure's end")
            return app, pane.result, str(app.query_one("#verdict").render())

    try:
        app, result, shown = asyncio.run(go())
    finally:
        session.close()
    print("stages (s):", {k: round(v, 1) for k, v in result.state_s.items()})
    assert result.outcome == Outcome.PERCHING, result.reason
    record = json.loads((tmp_path / "procedure.json").read_text())
    assert record["outcome"] == "perching" and record["tlog"] is None  # this session kept none
    assert (tmp_path / "landing.png").is_file() and list((tmp_path / "scans").iterdir())
    assert "r_pa" in shown and "stages (s):" in shown and "roughness" in shown
    # the landing stage is within its budget of the vehicle's time (5x the wall's here). The
    # operator's 53 s hover came with 1 Hz heartbeats, 5 s of SITL's time apart at speed-up
    # 5: its FS_GCS trips; this test with 1 Hz ends "switched to RTL while landing"
    assert result.state_s[State.LANDING] * rig.config.speedup < BUDGETS[State.LANDING].expected_s
    assert not any("has taken" in e for e in app.events), [e for e in app.events if "has taken" in e]
    crossing = rig.roof_crossing(result.zone_centre_map_m[2])
    assert crossing is not None, "the vehicle never came down through the roof's height"
    assert float(np.hypot(*(crossing[:2] - np.asarray(result.zone_centre_map_m[:2])))) < 0.3


class HeartbeatTap:
    """``heartbeat_tap`` in a process of its own: the hop the TUI connects through, timing
    the GCS heartbeats where the vehicle's side receives them."""

    def __init__(self, sitl_port: int) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "tests.gcs.sitl.heartbeat_tap", str(sitl_port)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            cwd=REPO,
        )
        self.port = int(self.proc.stdout.readline())

    def cut(self) -> float:
        """Drop everything from now on; the tap's monotonic time of the cut."""
        self.proc.stdin.write("cut\n")
        self.proc.stdin.flush()
        return float(self.proc.stdout.readline())

    def times(self) -> list[float]:
        """End the tap; every heartbeat's arrival (its monotonic clock, the same as ours)."""
        out, _ = self.proc.communicate(timeout=20)
        return json.loads(out.strip().splitlines()[-1])

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def test_a_busy_tui_keeps_its_heartbeats_and_a_cut_link_mid_flight_is_a_banner_within_2_s(
    rig, city, tmp_path
):
    tap = HeartbeatTap(int(rig.url.rsplit(":", 1)[1]))
    inbox = LinkInbox()
    try:
        session = _connect(f"udpout:127.0.0.1:{tap.port}", inbox)

        async def go():
            app = VantageApp(city, SPEC, session, out_dir=tmp_path, link_inbox=inbox)
            async with app.run_test(size=SIZE) as pilot:
                await until(pilot, lambda: session.vehicle.failsafe is not None, 20, "the failsafe read")
                # a coverage plan of 200 m of the map: the UI's process is busy with it
                canvas = app.query_one(MapCanvas)
                canvas.centre_on(
                    city.frame.to_local(1.2841, 103.8515)[:2], m_per_dot=200.0 / (canvas.size.width * 2)
                )
                await pilot.press("C")
                plans = app.query_one(PlanPane)
                busy_from = time.monotonic()
                await until(pilot, lambda: plans.coverage_plan is not None, 240, "the coverage plan")
                busy_to = time.monotonic()
                # take off by the keys, asked first, and cut the link in the air
                await pilot.press("v", "A")
                await _answer(pilot, app)
                await until(pilot, lambda: session.vehicle.state.armed, 20, "the arming")
                await pilot.press("T")
                await _answer(pilot, app)
                await until(pilot, lambda: session.vehicle.state.alt_rel_m > 5, 60, "the climb")
                banner = app.query_one(LinkBanner)
                assert not banner.display
                cut = tap.cut()
                await until(pilot, lambda: banner.display, 5, "the banner")
                shown_after_s = time.monotonic() - cut
                return app, busy_from, busy_to, shown_after_s, str(banner.render())

        try:
            app, busy_from, busy_to, shown_after_s, text = asyncio.run(go())
        finally:
            session.close()
        beats = [t for t in tap.times() if busy_from <= t <= busy_to]
    finally:
        tap.stop()
    busy_s = busy_to - busy_from
    gaps = np.diff(beats)
    period = 1 / HEARTBEAT_HZ
    worst = np.sort(gaps)[-3:].round(3).tolist()
    print(
        f"busy {busy_s:.1f} s: {len(beats)} heartbeats, longest gaps {worst} s; banner {shown_after_s:.2f} s"
    )
    assert busy_s > 5, f"the plan took {busy_s:.1f} s: not a busy UI"
    # the rate held over the plan, and no gap near the vehicle's failsafe: FS_GCS_TIMEOUT 5 s of
    # SITL's time is 1 s of the wall's at speed-up 5 (the plan in the UI's own process had
    # left a 2.16 s gap; in its child the longest are 0.2-0.5 s, timed in a process of its own)
    assert len(beats) >= 0.95 * busy_s * HEARTBEAT_HZ, (len(beats), busy_s)
    assert gaps.max() < 4 * period, f"longest gap {gaps.max():.2f} s at {HEARTBEAT_HZ:g} Hz"
    assert shown_after_s < 2.0, f"the banner came {shown_after_s:.2f} s after the cut"
    assert "LINK LOST" in text and "RTL after 5 s" in text
    assert app.sub_title.startswith("LINK LOST")
    assert math.isfinite(gaps.mean())
