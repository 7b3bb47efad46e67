"""A recorded ArduCopter SITL session, replayed: the TUI shows the vehicle the recording
saw (its type, its mode, armed or not, where it stood), with no SITL running any more."""

from __future__ import annotations

import asyncio
import time

from gcs.replay import ReplaySession, read_tlog
from gcs.tui.app import VantageApp
from gcs.vehicle import Vehicle
from missions.procedures.procedure_file import load_procedure
from tests.conftest import DATA
from tests.gcs.tui.test_tui import SIZE, until

SPEC = load_procedure(DATA / "procedures" / "parliament_house.toml")


def test_a_sitl_session_replayed_into_the_tui(sitl_copter, singapore, tmp_path):
    tlog = tmp_path / "sitl.tlog"
    with Vehicle.connect(sitl_copter.url, wait_s=15.0, tlog_path=tlog) as v:
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and (v.state.lat_deg != v.state.lat_deg or not v.state.mav_type):
            time.sleep(0.1)  # a position (nan until GPS) and a heartbeat folded into the state
        live = v.state
    assert len(read_tlog(tlog)) > 20

    async def go():
        session = ReplaySession(tlog, speed=4.0)
        try:
            app = VantageApp(singapore, SPEC, session, out_dir=tmp_path)
            async with app.run_test(size=SIZE) as pilot:

                def panel() -> str:
                    return str(app.query_one("#vehicle-panel-0").render())

                await until(pilot, lambda: live.mode in panel(), 5, "the replayed mode in the panel")
                st = session.vehicle.state
                assert st.mav_type == live.mav_type and st.autopilot == live.autopilot
                assert abs(st.lat_deg - live.lat_deg) < 1e-5 and abs(st.lon_deg - live.lon_deg) < 1e-5
        finally:
            session.close()

    asyncio.run(go())
