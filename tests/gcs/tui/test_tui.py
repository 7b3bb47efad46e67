"""The terminal UI driven by key presses (``App.run_test`` and ``Pilot``): the map, a perch
plan, a coverage plan uploaded to two simulated planes, and perch-and-stare on a simulated
GPS-denied copter approved by a key press, or aborted by one."""

from __future__ import annotations

import asyncio
import json

import numpy as np
import pytest

from gcs.mavlink import mavlink
from gcs.sim.config import SimConfig
from gcs.sim.copter import CopterParams
from gcs.sim.estimate import DriftParams
from gcs.sim.in_process import start_simulated
from gcs.tui.app import VantageApp
from gcs.tui.landing_pane import LandingPane
from gcs.tui.map_canvas import MapCanvas
from gcs.tui.mission_pane import MissionPane
from gcs.tui.modals import ApprovalScreen, ConfirmScreen
from gcs.tui.plan_pane import PlanPane
from missions.procedures.procedure_file import load_procedure
from tests.conftest import DATA

SPEC = load_procedure(DATA / "procedures" / "parliament_house.toml")
SIZE = (160, 48)


async def until(pilot, predicate, timeout_s: float, what: str):
    for _ in range(int(timeout_s / 0.05)):
        if predicate():
            return
        await pilot.pause(0.05)
    raise AssertionError(f"timed out after {timeout_s:g} s waiting for {what}")


def plans(app) -> PlanPane:
    return app.query_one(PlanPane)


def landing(app) -> LandingPane:
    return app.query_one(LandingPane)


def canvas_text(app) -> str:
    canvas = app.query_one(MapCanvas)
    return "".join(canvas.render_line(y).text for y in range(canvas.size.height))


def test_map_pans_zooms_toggles_layers_and_reads_the_cursor(singapore, tmp_path):
    async def go():
        app = VantageApp(singapore, SPEC, out_dir=tmp_path)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause(0.1)  # the canvas takes the focus after the first refresh
            canvas = app.query_one(MapCanvas)
            before = canvas_text(app)
            assert any("\u2800" < ch <= "\u28ff" for ch in before)  # braille building outlines
            scale = canvas.m_per_dot
            await pilot.press("plus")
            assert canvas.m_per_dot < scale
            centre = canvas.centre.copy()
            await pilot.press("right", "up")
            assert canvas.centre[0] > centre[0] and canvas.centre[1] > centre[1]
            await pilot.click(MapCanvas, offset=(10, 5))
            readout = str(app.query_one("#cursor").render())
            assert "cursor" in readout and "1.2" in readout  # Singapore's latitude
            shown = canvas_text(app)
            await pilot.press("1")  # buildings off
            assert canvas_text(app) != shown and "buildings" not in canvas.shown
            assert canvas.frame_ms < 500

    asyncio.run(go())


def test_perch_plan_from_the_target_fills_the_table_and_the_map(singapore, tmp_path):
    async def go():
        app = VantageApp(singapore, SPEC, out_dir=tmp_path)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("P")
            # the pane has the plan, then the app draws it (its message is handled a moment later)
            await until(pilot, lambda: len(app.scene.perches_m) > 0, 20, "the perch plan on the map")
            table = app.query_one("#results")
            assert table.row_count == len(plans(app).perch_plan.perches) == 3
            assert len(app.scene.perches_m) == 3
            await pilot.press("e")  # the copter mission to perch 1, as files
            assert (tmp_path / "perch.plan").exists() and (tmp_path / "perch.waypoints").exists()

    asyncio.run(go())


def test_coverage_of_the_view_is_planned_and_uploaded_to_two_simulated_planes(singapore, tmp_path):
    async def go():
        app = VantageApp(singapore, SPEC, out_dir=tmp_path)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause(0.1)
            canvas = app.query_one(MapCanvas)
            centre = singapore.frame.to_local(1.2841, 103.8515)[:2]
            canvas.centre_on(centre, m_per_dot=120.0 / (canvas.size.width * 2))  # about 120 m across
            await pilot.press("C")
            await until(pilot, lambda: len(app.scene.paths_m) > 0, 120, "the coverage plan on the map")
            plan = plans(app).coverage_plan
            assert len(plan.uavs) == 2 and plan.coverage_fraction > 0.8
            assert app.query_one("#results").row_count == 2 and len(app.scene.paths_m) == 2
            status = str(app.query_one("#plan-status").render())
            assert "; 2 UAVs" in status and "gimbal v2, camera v2 (no vehicle's release known" in status
            # the protocol fields build the missions an older release takes
            app.query_one("#gimbal").value, app.query_one("#camera").value = "v1", "v1"
            commands = {it.command for it in plans(app).coverage_missions()[0]["mission"].items}
            assert {mavlink.MAV_CMD_DO_MOUNT_CONTROL, mavlink.MAV_CMD_DO_DIGICAM_CONTROL} <= commands
            assert mavlink.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW not in commands
            app.query_one("#gimbal").value, app.query_one("#camera").value = "auto", "auto"
            await pilot.press("u")  # starts two simulated planes: asked first
            assert len(plans(app).uploads) == 0
            await pilot.press("y")
            await until(pilot, lambda: len(plans(app).uploads) == 4, 60, "the uploads")
            assert all(u["verified"] for u in plans(app).uploads)
            await pilot.press("e")
            assert (tmp_path / "uav1.plan").exists() and (tmp_path / "uav2.kml").exists()

    asyncio.run(go())


def simulated_copter(city, speedup: float = 30.0):
    home = SPEC.home_map_m(city)
    config = SimConfig(
        speedup=speedup,
        gps_denied=True,
        drift=DriftParams(6.0, 8.0, seed=5),
        home_map_m=(float(home[0]), float(home[1])),
        copter=CopterParams(max_climb_m_s=5.0, max_descent_m_s=3.0),
    )
    return start_simulated(city, config)


@pytest.mark.parametrize("key, outcome", [("a", "perching"), ("x", "aborted")], ids=["approve", "abort"])
def test_perch_and_stare_on_the_simulator_decided_by_a_key(singapore, tmp_path, key, outcome):
    async def go():
        with simulated_copter(singapore) as session:
            app = VantageApp(singapore, SPEC, session, out_dir=tmp_path)
            async with app.run_test(size=SIZE) as pilot:
                await pilot.pause(0.1)
                await pilot.press("r")  # asked first: it takes off
                await pilot.pause(0.3)
                assert landing(app).procedure is None and session.sim.kin.on_ground
                await pilot.press("y")
                await until(
                    pilot,
                    lambda: isinstance(app.screen, ApprovalScreen) and app.screen.query("#approval-verdict"),
                    60,
                    "the approval modal",
                )
                verdict = str(app.screen.query_one("#approval-verdict").render())
                assert "r_pa" in verdict and "roughness" in verdict and "LAND" in verdict
                assert not session.sim.kin.on_ground  # nothing descends before the key
                await pilot.press(key)
                await until(pilot, lambda: landing(app).result is not None, 90, "the procedure's end")
                assert landing(app).result.outcome == outcome, landing(app).result.reason
                # the record, as ``vantage run`` writes it, and the outcome with its numbers
                record = json.loads((tmp_path / "procedure.json").read_text())
                assert record["outcome"] == outcome and record["state_s"] and record["log"]
                assert any(f"saved in {tmp_path / 'scans'}" in e for e in app.events)
                shown = str(app.query_one("#verdict").render())
                assert "r_pa" in shown and "stages (s):" in shown and "procedure.json" in shown
                if outcome == "perching":
                    centre = np.asarray(landing(app).result.zone_centre_map_m)
                    error_m = np.hypot(*(session.sim.true_position_m[:2] - centre[:2]))
                    assert error_m < 0.3
                    assert f"landed error {error_m:.2f} m (the simulator's truth)" in shown
                    assert "roughness" in shown and "landing" in record["state_s"]
                    assert (tmp_path / "landing.png").is_file()
                else:
                    assert session.sim.mode.name == "BRAKE" and not session.sim.kin.on_ground
                    # the operator brings it home, and the procedure can run again
                    await pilot.press("v", "R")
                    await pilot.pause(0.2)
                    await pilot.press("y")
                    await until(pilot, lambda: not session.sim.armed, 60, "the RTL's landing and disarm")
                    await until(pilot, lambda: not session.vehicle.state.armed, 5, "the disarm heard")
                    await pilot.press("l", "r")
                    await pilot.pause(0.3)
                    await pilot.press("y")
                    await until(pilot, lambda: session.sim.armed, 30, "the second run's arming")
                    waits = lambda: "waiting for" in landing(app).stage_line()[0]  # noqa: E731
                    await until(pilot, waits, 10, "the stage line")
                    await pilot.press("x")
                    await until(pilot, lambda: landing(app).result is not None, 30, "the second run's end")
                    log = [t.state for t in landing(app).result.log]
                    assert "arming" in log, landing(app).result.reason
                assert app.query_one("#cloud").xyz is not None  # the scan was shown
                assert any("approval" in e for e in app.events)
                assert any("vehicle 1:" in e for e in app.events)  # its status texts reached the log

    asyncio.run(go())


def test_mission_tab_uploads_downloads_and_compares_with_the_plan(singapore, tmp_path):
    async def go():
        with simulated_copter(singapore) as session:
            app = VantageApp(singapore, SPEC, session, out_dir=tmp_path)
            async with app.run_test(size=SIZE) as pilot:
                await pilot.pause(0.1)
                await pilot.press("P")
                await until(
                    pilot, lambda: app.query_one(MissionPane).planned is not None, 20, "the planned mission"
                )
                await pilot.press("i", "U", "y")  # replacing the vehicle's mission is asked first
                await until(pilot, lambda: any("mission upload" in e for e in app.events), 20, "the upload")
                assert any("verified" in e and "NOT" not in e for e in app.events if "mission upload" in e)
                await pilot.press("D")
                await until(
                    pilot, lambda: any("mission download" in e for e in app.events), 20, "the download"
                )
                assert any("same as the plan" in e for e in app.events)
                await pilot.press("K")
                await pilot.press("y")
                await until(pilot, lambda: any("mission clear" in e for e in app.events), 20, "the clear")
                assert session.sim.missions.missions[0] == []
                # a download after it says what the vehicle holds against the plan, not an upload
                await pilot.press("D")
                holds = lambda: [e for e in app.events if "mission download" in e]  # noqa: E731
                await until(pilot, lambda: len(holds()) == 2, 20, "the second download")
                planned = len(app.query_one(MissionPane).planned.items)
                assert f"vehicle holds 0 items; not the plan ({planned} items planned)" in holds()[-1]
                assert "sent" not in holds()[-1]

    asyncio.run(go())


def test_a_bad_parameter_is_named_and_nothing_is_planned(singapore, tmp_path):
    async def go():
        app = VantageApp(singapore, SPEC, out_dir=tmp_path)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause(0.1)
            app.query_one("#perch-params-camera_range_m").value = "-5"
            await pilot.press("P")
            await pilot.pause(0.2)
            assert plans(app).perch_plan is None
            assert "camera_range_m" in str(app.query_one("#plan-status").render())
            app.query_one("#coverage-params-camera-aov_deg").value = "wide"
            await pilot.press("C")
            await pilot.pause(0.2)
            assert plans(app).coverage_plan is None and "aov_deg" in str(
                app.query_one("#plan-status").render()
            )
            app.query_one("#coverage-params-camera-aov_deg").value = "45"
            app.query_one("#workers").value = "two"
            await pilot.press("C")
            await pilot.pause(0.2)
            status = str(app.query_one("#plan-status").render())
            assert plans(app).coverage_plan is None and "workers: 'two' is not a whole number" in status

    asyncio.run(go())


def test_vehicle_actions_ask_first_and_then_act(singapore, tmp_path):
    async def go():
        with simulated_copter(singapore) as session:
            app = VantageApp(singapore, SPEC, session, out_dir=tmp_path)
            async with app.run_test(size=SIZE) as pilot:
                await pilot.pause(0.1)
                await pilot.press("v", "A", "n")  # asked, and declined
                await pilot.pause(0.3)
                assert not session.sim.armed
                await pilot.press("A", "y")
                await until(pilot, lambda: session.sim.armed, 5, "arming")
                await pilot.press("T", "y")
                await until(
                    pilot,
                    lambda: session.sim.kin.position_m[2] > session.sim.estimate.home_m[2] + 9,
                    20,
                    "take-off",
                )
                await pilot.press("H", "y")
                await until(pilot, lambda: session.sim.mode.name == "BRAKE", 5, "hold")

                def panel() -> str:
                    return str(app.query_one("#vehicle-panel-0").render())

                await until(pilot, lambda: "ARMED" in panel() and "BRAKE" in panel(), 3, "the panel's update")
                await pilot.press("M")  # the mode list, then BRAKE, confirmed
                await pilot.pause(0.2)
                modes = app.screen.query_one("#modes")
                modes.highlighted = modes.option_count and app.screen.names.index("BRAKE")
                await pilot.press("enter", "y")
                await until(pilot, lambda: session.sim.mode.name == "BRAKE", 5, "the BRAKE mode")

    asyncio.run(go())


def test_connect_by_url_and_start_a_simulator_from_the_ui(singapore, tmp_path):
    from gcs.link import open_connection
    from gcs.mock_links import free_udp_port
    from gcs.sim.vehicle import SimVehicle

    port = free_udp_port()
    remote = SimVehicle(open_connection(f"udpout:127.0.0.1:{port}", system_id=7), None, SimConfig()).start()

    async def go():
        app = VantageApp(singapore, SPEC, out_dir=tmp_path)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause(0.1)
            await pilot.press("c")
            await pilot.pause(0.1)
            app.screen.query_one("#url").value = f"udpin:127.0.0.1:{port}"
            await pilot.press("enter")
            await until(pilot, lambda: len(app.sessions) == 1, 20, "the connection")
            assert app.vehicle.info.system_id == 7
            await pilot.press("S")  # the simulator key belongs to the Vehicle tab: nothing here
            await pilot.pause(0.2)
            assert len(app.sessions) == 1
            await pilot.press("v", "S", "y")
            await until(pilot, lambda: len(app.sessions) == 2, 10, "the simulator")
            await until(
                pilot, lambda: "vehicle 8" in str(app.query_one("#vehicle-panel-1").render()), 5, "its panel"
            )

    try:
        asyncio.run(go())
    finally:
        remote.stop()


def test_parameters_tab_fetches_searches_and_sets_after_asking(singapore, tmp_path):
    async def go():
        with simulated_copter(singapore) as session:
            app = VantageApp(singapore, SPEC, session, out_dir=tmp_path)
            async with app.run_test(size=SIZE) as pilot:
                await pilot.pause(0.1)
                await pilot.press("F")
                pane = app.query_one("#params-pane")
                await until(pilot, lambda: "RTL_ALT" in pane.params, 10, "the parameter list")
                table = app.query_one("#params-table")
                app.query_one("#params-search").value = "rtl"
                await until(pilot, lambda: table.row_count == 1, 3, "the search")
                table.focus()
                await pilot.press("enter")  # edit RTL_ALT ...
                await pilot.pause(0.2)
                value = app.screen.query_one("#value")
                value.value = "4500"
                await pilot.press("enter", "n")  # ... and decline: nothing is sent
                await pilot.pause(0.5)
                assert session.sim.modes.rtl_altitude_m == 30.0
                table.focus()
                await pilot.press("enter")
                await pilot.pause(0.2)
                app.screen.query_one("#value").value = "4500"
                await pilot.press("enter", "y")
                await until(pilot, lambda: session.sim.modes.rtl_altitude_m == 45.0, 5, "the set")
                await until(
                    pilot, lambda: any("RTL_ALT: 3000 -> 4500" in e for e in app.events), 3, "the log"
                )

    asyncio.run(go())


def test_every_key_runs_an_action_the_app_has_and_help_and_palette_list_it(singapore, tmp_path):
    from textual.actions import parse

    from gcs.tui.actions import ACTIONS

    async def go():
        app = VantageApp(singapore, SPEC, out_dir=tmp_path)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause(0.1)
            for a in ACTIONS:  # a typo in the table would be a key that does nothing
                _namespace, name, _args = parse(a.action)
                assert callable(getattr(app, f"action_{name}", None)), a
            await pilot.press("question_mark")
            await pilot.pause(0.1)
            shown = str(app.screen.query_one("#help-text").render())
            for a in ACTIONS:
                assert f"{a.key_label:<3} {a.help}" in shown, a
            assert "a approves the descent" in shown  # the approval window's own keys
            assert not app.screen.query("Button")  # help asks nothing
            await pilot.press("escape")
            titles = {c.title for c in app.get_system_commands(app.screen)}
            assert {a.palette for a in ACTIONS if a.palette} <= titles

    asyncio.run(go())


def test_quitting_with_a_vehicle_connected_asks_first(singapore, tmp_path):
    async def go():
        with simulated_copter(singapore) as session:
            app = VantageApp(singapore, SPEC, session, out_dir=tmp_path)
            async with app.run_test(size=SIZE) as pilot:
                await until(pilot, lambda: session.vehicle.failsafe is not None, 10, "the failsafe read")
                await pilot.press("q")  # the heartbeat would stop: the vehicle's failsafe is named
                await until(pilot, lambda: isinstance(app.screen, ConfirmScreen), 5, "the question")
                assert "GCS heartbeat stops" in app.screen.question and "failsafe" in app.screen.question
                await pilot.press("n")
                await pilot.pause(0.2)
                assert app.is_running and not isinstance(app.screen, ConfirmScreen)
                await pilot.press("q", "y")
                await until(pilot, lambda: not app.is_running, 5, "the app's exit")

    asyncio.run(go())
