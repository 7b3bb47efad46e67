"""``vantage tui``: the operator's terminal UI over the functions the command line uses.

Tabs: Map (buildings by height, overlays, cursor), Plan (perch and coverage, run in
workers, exported as missions), Vehicle (state and actions, each confirmed), Landing (the
scan, the match and the zone verdict) and Log (status texts and the procedure's
transitions). Everything that blocks runs in a worker thread; the UI thread only draws.
The approval modal is the only way the UI commands a descent.
"""

from __future__ import annotations

import contextlib
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
from textual import work
from textual.app import App, ComposeResult, SystemCommand
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.widgets import (
    DataTable,
    Footer,
    Header,
    Input,
    Label,
    ProgressBar,
    RichLog,
    Static,
    TabbedContent,
    TabPane,
)

from gcs.conventions import Autopilot
from gcs.tui.cloud_view import CloudView
from gcs.tui.map_canvas import MapCanvas
from gcs.tui.map_layers import LAYERS, MapScene, VehicleMark
from gcs.tui.mission_pane import MissionPane
from gcs.tui.modals import ApprovalScreen, ConfirmScreen, ConnectScreen, ModeScreen
from gcs.tui.params_form import ParamsForm
from gcs.tui.params_pane import ParamsPane
from gcs.tui.vehicle_panel import VehiclePanel
from planning.coverage.params import CoverageParams
from planning.coverage.stage import Stage
from planning.errors import VantageError
from planning.perch.params import PerchParams
from planning.perch.target import Poi

HELP = """[b]Vantage keys[/]
m p v i l g tabs: map, plan, vehicle, mission, landing, log
c  S        connect to a vehicle by URL, start a simulated copter
U D K       upload the planned mission, download it (compared with the plan), clear it
w  F        the parameters tab; fetch the vehicle's list (enter on a row edits, asking first)
arrows + -  pan and zoom the map (mouse wheel zooms, a click moves the cursor)
1..7        layers: buildings, hazards, surface, vantage points, paths, perches, vehicles
t           target (point of interest) at the cursor      z  hazard at the cursor
P           plan perches for the target                  C  plan coverage of the view
e           export the last plan as missions (out/tui)   u  upload coverage to two simulated planes
r           run perch-and-stare on the vehicle           x  abort it (the vehicle holds)
A  T  H  R  L   arm, take off, hold, RTL, land (each asks first)   M  pick a flight mode
?           this help          ctrl+p  command palette          q  quit
"""


class VantageApp(App):
    CSS_PATH = "vantage.tcss"
    TITLE = "Vantage"
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("m", "tab('map')", "Map"),
        Binding("p", "tab('plan')", "Plan"),
        Binding("v", "tab('vehicle')", "Vehicle"),
        Binding("i", "tab('mission')", "Mission"),
        Binding("l", "tab('landing')", "Landing"),
        Binding("U", "mission('upload')", "Upload", show=False),
        Binding("D", "mission('download')", "Download", show=False),
        Binding("K", "mission('clear')", "Clear", show=False),
        Binding("g", "tab('log')", "Log"),
        Binding("w", "tab('parameters')", "Params", show=False),
        Binding("F", "fetch_params", "Fetch params", show=False),
        Binding("t", "set_target", "Target"),
        Binding("z", "add_hazard", "Hazard", show=False),
        Binding("P", "plan_perch", "Plan perch"),
        Binding("C", "plan_coverage", "Coverage", show=False),
        Binding("e", "export", "Export", show=False),
        Binding("u", "upload_coverage", "Upload", show=False),
        Binding("r", "run_procedure", "Perch & stare"),
        Binding("x", "abort", "Abort"),
        Binding("A", "vehicle('arm')", "Arm", show=False),
        Binding("T", "vehicle('takeoff')", "Take off", show=False),
        Binding("H", "vehicle('hold')", "Hold", show=False),
        Binding("R", "vehicle('rtl')", "RTL", show=False),
        Binding("L", "vehicle('land')", "Land", show=False),
        Binding("M", "mode", "Mode", show=False),
        Binding("c", "connect", "Connect"),
        Binding("S", "start_sim", "Simulator", show=False),
        Binding("question_mark", "help", "Help"),
        Binding("q", "quit", "Quit"),
        *[Binding(key, f"layer('{name}')", label, show=False) for name, key, label in LAYERS],
    ]

    def __init__(
        self,
        city,
        spec=None,
        session=None,
        out_dir: str | Path = "out/tui",
        more_sessions=(),
        signing_key=None,
    ) -> None:
        super().__init__()
        self.signing_key = signing_key
        self.record_tlog = True  # each vehicle connected from the TUI is recorded (gcs.tlog)
        self._owned: list = []  # sessions the app started, and stops
        self.city, self.spec, self.session = city, spec, session
        self.sessions = [s for s in (session, *more_sessions) if s is not None]
        self.vehicle = session.vehicle if session is not None else None
        self.out_dir = Path(out_dir)
        self.scene = MapScene(city)
        if spec is not None:
            self.scene.target_m = tuple(spec.target(city).centre_m)
        self.perch_plan = None
        self.coverage_plan = None
        self.coverage_area = None
        self.planned_mission = None
        self._home_m = None
        self.coverage_params = CoverageParams()
        self.procedure = None
        self.result = None
        self.uploads: list[dict] = []
        self._texts_seen: dict[int, int] = {}
        self.events: list[str] = []  # what the Log tab shows, as plain text
        self._trails: dict[int, list[tuple[float, float]]] = {}

    # --- layout ----------------------------------------------------------------------------
    def compose(self) -> ComposeResult:
        yield Header()
        with TabbedContent(initial="map", id="tabs"):
            with TabPane("Map", id="map"), Horizontal():
                yield MapCanvas(self.scene, id="canvas")
                with Vertical(id="side"):
                    yield Static("", id="cursor")
                    yield Static(self._layers_text(), id="layers")
                    for i, sess in enumerate(self.sessions):
                        yield VehiclePanel(sess.vehicle, id=f"vehicle-summary-{i}", classes="vehicle-summary")
            with TabPane("Plan", id="plan"), Horizontal():
                with VerticalScroll(id="forms"):
                    with Horizontal(id="run-form"):
                        yield Label("coverage interval m")
                        yield Input("4.0", id="interval_m", type="number")
                        yield Label("UAVs")
                        yield Input("2", id="uavs", type="integer")
                        yield Label("Ray workers (0: here)")
                        yield Input("0", id="workers", type="integer")
                    yield Label("[b]perch[/] (thesis table 3.1)")
                    yield ParamsForm(PerchParams, "perch", id="perch-params", classes="params")
                    yield Label("[b]coverage[/] (thesis ch. 2)")
                    yield ParamsForm(CoverageParams, "coverage", id="coverage-params", classes="params")
                with Vertical(id="plan-results"):
                    yield ProgressBar(total=1, id="progress", show_eta=False)
                    yield Static("P plans perches, C coverage of the map's view", id="plan-status")
                    yield DataTable(id="results")
            with TabPane("Vehicle", id="vehicle"), Horizontal(id="vehicle-row"):
                for i, sess in enumerate(self.sessions):
                    yield VehiclePanel(sess.vehicle, id=f"vehicle-panel-{i}", classes="vehicle-panel")
                if not self.sessions:
                    yield Static("no vehicle yet: c connects by URL, S starts a simulator", id="no-vehicle")
            with TabPane("Mission", id="mission"):
                yield MissionPane(id="mission-pane")
            with TabPane("Parameters", id="parameters"):
                yield ParamsPane(id="params-pane")
            with TabPane("Landing", id="landing"), Horizontal():
                yield CloudView(id="cloud")
                yield Static("no scan yet: r runs perch-and-stare", id="verdict")
            with TabPane("Log", id="log"):
                yield RichLog(id="events", markup=True, wrap=True)
        yield Footer()

    def on_mount(self) -> None:
        self.call_after_refresh(self.query_one(MapCanvas).focus)
        table = self.query_one("#results", DataTable)
        table.add_columns("#", "what", "where", "detail")
        if self.sessions:
            self.set_interval(0.5, self._poll_vehicles)
        self.log_event("Vantage ready: ? for help")

    def _layers_text(self) -> str:
        canvases = self.query(MapCanvas)
        canvas_layers = canvases.first().shown if canvases else {n for n, _, _ in LAYERS}
        return "\n".join(
            f"{key} [{'x' if name in canvas_layers else ' '}] {label}" for name, key, label in LAYERS
        )

    def get_system_commands(self, screen):
        """The command palette (ctrl+p) lists every Vantage action beside Textual's own."""
        yield from super().get_system_commands(screen)
        for title, action in (
            ("Plan perches for the target", self.action_plan_perch),
            ("Plan coverage of the view", self.action_plan_coverage),
            ("Export the coverage missions", self.action_export),
            ("Upload coverage to two simulated planes", self.action_upload_coverage),
            ("Run perch-and-stare", self.action_run_procedure),
            ("Abort perch-and-stare (hold)", self.action_abort),
            ("Set the target at the cursor", self.action_set_target),
            ("Upload the planned mission", lambda: self.action_mission("upload")),
            ("Download the vehicle's mission", lambda: self.action_mission("download")),
            ("Clear the vehicle's mission", lambda: self.action_mission("clear")),
            ("Arm", lambda: self.action_vehicle("arm")),
            ("Take off", lambda: self.action_vehicle("takeoff")),
            ("Hold", lambda: self.action_vehicle("hold")),
            ("Return to launch", lambda: self.action_vehicle("rtl")),
            ("Land", lambda: self.action_vehicle("land")),
            ("Flight mode...", self.action_mode),
            ("Fetch the vehicle's parameters", self.action_fetch_params),
            ("Connect to a vehicle...", self.action_connect),
            ("Start a simulated copter", self.action_start_sim),
        ):
            yield SystemCommand(title, f"Vantage: {title.lower()}", action)

    # --- small actions ---------------------------------------------------------------------
    def action_fetch_params(self) -> None:
        if self.vehicle is None:
            self.log_event("[red]no vehicle[/]: c connects by URL, S starts a simulator")
            return
        self.action_tab("parameters")
        self.query_one("#params-pane", ParamsPane).fetch(self.vehicle)

    def on_params_pane_changed(self, event: ParamsPane.Changed) -> None:
        self.log_event(f"parameter {event.name}: {event.before:g} -> {event.after:g} (confirmed)")

    def action_tab(self, tab: str) -> None:
        self.query_one("#tabs", TabbedContent).active = tab
        if tab == "map":
            self.query_one(MapCanvas).focus()

    def action_layer(self, name: str) -> None:
        self.query_one(MapCanvas).toggle(name)
        self.query_one("#layers", Static).update(self._layers_text())

    def action_help(self) -> None:
        self.push_screen(_HelpScreen())

    def on_map_canvas_cursor_moved(self, message: MapCanvas.CursorMoved) -> None:
        lat, lon, _ = self.city.frame.to_geodetic(np.array([message.x_m, message.y_m, 0.0]))
        self.query_one("#cursor", Static).update(
            f"cursor {message.x_m:.1f}, {message.y_m:.1f} m\n{lat:.6f}, {lon:.6f}"
        )

    def action_set_target(self) -> None:
        x, y = self.query_one(MapCanvas).cursor_m
        self.scene.target_m = (float(x), float(y), 0.0)
        self.query_one(MapCanvas).redraw()
        self.log_event(f"target set at {x:.1f}, {y:.1f} m")

    def action_add_hazard(self) -> None:
        x, y = self.query_one(MapCanvas).cursor_m
        self.scene.hazards_m.append((float(x), float(y), 30.0))
        self.query_one(MapCanvas).redraw()
        self.log_event(f"hazard at {x:.1f}, {y:.1f} m")

    def log_event(self, text: str) -> None:
        stamp = time.strftime("%H:%M:%S")
        self.events.append(f"{stamp} {text}")
        self.query_one("#events", RichLog).write(f"[dim]{stamp}[/] {text}")

    def _number(self, field: str, cast=float):
        widget = self.query_one(f"#{field}", Input)
        try:
            value = cast(widget.value)
        except ValueError:
            raise ValueError(f"{field}: {widget.value!r} is not a number") from None
        if value <= 0:
            raise ValueError(f"{field} must be > 0")
        return value

    # --- planning --------------------------------------------------------------------------
    def action_plan_perch(self) -> None:
        if self.scene.target_m is None:
            self.notify("set a target first (t at the cursor)", severity="warning")
            return
        try:
            params = self.query_one("#perch-params", ParamsForm).value()
        except (ValueError, VantageError) as exc:
            self.notify(str(exc), severity="error")
            self.query_one("#plan-status", Static).update(f"[red]{exc}[/]")
            return
        self.query_one("#plan-status", Static).update("planning perches...")
        self._plan_perch(Poi(self.scene.target_m), params)

    @work(thread=True, exclusive=True, group="plan")
    def _plan_perch(self, target, params) -> None:
        from planning.perch.planner import plan_perch

        try:
            plan = plan_perch(self.city, target, params)
        except Exception as exc:  # a planning failure is shown, never a crash
            self.call_from_thread(self._plan_failed, str(exc))
            return
        self.call_from_thread(self._show_perches, plan)

    def _plan_failed(self, text: str) -> None:
        self.query_one("#plan-status", Static).update(f"[red]{text}[/]")
        self.log_event(f"[red]plan failed:[/] {text}")

    def _show_perches(self, plan) -> None:
        self.perch_plan = plan
        self.scene.perches_m = [p.position_m for p in plan.perches]
        self.scene.perch_edges_m = plan.feasible_edges_m
        self.query_one(MapCanvas).redraw()
        table = self.query_one("#results", DataTable)
        table.clear()
        for rank, p in enumerate(plan.perches, 1):
            d = p.as_dict(self.city.frame)
            table.add_row(str(rank), "perch", f"{d['lat']:.6f}, {d['lon']:.6f}",
                          f"roof {p.building_id}, {p.distance_m:.1f} m, corner {p.at_corner}")  # fmt: skip
        self._plan_perch_mission(plan)
        ms = sum(plan.timing_s.values()) * 1000
        self.query_one("#plan-status", Static).update(f"{len(plan.perches)} perches in {ms:.0f} ms")
        self.log_event(f"perch plan: {len(plan.perches)} perches")

    def _plan_perch_mission(self, plan) -> None:
        """The copter mission to the first perch, as the procedure would upload it."""
        from missions.procedures.perch_mission import perch_leg

        if self.spec is None or not plan.perches:
            return
        p, proc = plan.perches[0], self.spec.procedure
        roof = float(self.city.top_m[p.building_index])
        try:
            leg = perch_leg(self.city, self._home(), p.position_m, roof, proc.scan_height_m, proc.corridor_m,
                            proc.transit_margin_m, proc.max_altitude_m)  # fmt: skip
        except Exception as exc:
            self.log_event(f"[red]no mission to the perch:[/] {exc}")
            return
        self.planned_mission = leg.mission
        self.query_one(MissionPane).show(leg.mission, "copter mission to perch 1")

    # --- mission transfer ------------------------------------------------------------------
    def action_mission(self, what: str) -> None:
        if self.vehicle is None:
            self.notify("no vehicle connected", severity="warning")
            return
        if what == "upload" and self.planned_mission is None:
            self.notify("no planned mission: plan perches (P) or coverage (C) first", severity="warning")
            return
        if what == "clear":
            self.push_screen(
                ConfirmScreen("Clear the vehicle's mission?"), lambda yes: yes and self._transfer(what)
            )
            return
        self._transfer(what)

    @work(thread=True, exclusive=True, group="transfer")
    def _transfer(self, what: str) -> None:
        from gcs.mission_transfer import same_items, wire_items

        pane = self.query_one(MissionPane)
        v = self.vehicle

        def progress(_phase, done, total) -> None:
            self.call_from_thread(pane.progress, done, total)

        try:
            if what == "upload":
                r = v.upload(self.planned_mission, progress=progress)
                ok = "verified" if r.verified else "NOT verified"
                text = f"uploaded {r.items} items, {ok} in {r.seconds:.1f} s"
            elif what == "download":
                got = v.missions.download(progress=progress)
                conventions = v.missions.conventions
                if self.planned_mission is None:
                    text = f"vehicle holds {len(got.items)} items"
                else:
                    diff = same_items(
                        wire_items(self.planned_mission, conventions),
                        wire_items(got, conventions),
                        conventions,
                    )
                    text = f"vehicle holds {len(got.items)} items: " + (
                        "same as the plan" if diff is None else diff
                    )
                self.call_from_thread(pane.show, got, "on the vehicle")
            else:
                v.missions.clear()
                text = "vehicle's mission cleared"
        except Exception as exc:
            text = f"[red]{what} failed:[/] {exc}"
        self.call_from_thread(pane.status, text)
        self.call_from_thread(self.log_event, f"mission {what}: {text}")

    def action_plan_coverage(self) -> None:
        import shapely

        try:
            interval, uavs = self._number("interval_m"), self._number("uavs", int)
            workers = self._ray_workers()
            params = self.query_one("#coverage-params", ParamsForm).value()
        except (ValueError, VantageError) as exc:
            self.notify(str(exc), severity="error")
            self.query_one("#plan-status", Static).update(f"[red]{exc}[/]")
            return
        self.coverage_params = params
        canvas = self.query_one(MapCanvas)
        a = canvas.to_map(0, canvas.size.height - 1)
        b = canvas.to_map(canvas.size.width - 1, 0)
        self.coverage_area = shapely.box(*np.minimum(a, b), *np.maximum(a, b))
        bar = self.query_one("#progress", ProgressBar)
        bar.update(total=len(Stage), progress=0)
        self.query_one("#plan-status", Static).update("planning coverage of the view...")
        self._plan_coverage(self.coverage_area, interval, uavs, params, workers)

    def _ray_workers(self) -> int:
        """0 plans in this process; N plans in tiles on a local Ray runtime of N workers."""
        text = self.query_one("#workers", Input).value.strip() or "0"
        if not text.isdigit():
            raise ValueError(f"workers: {text!r} is not a whole number (0 plans in this process)")
        return int(text)

    @work(thread=True, exclusive=True, group="plan")
    def _plan_coverage(self, area, interval, uavs, params, workers: int = 0) -> None:
        from planning.coverage.planner import plan_coverage

        def progress(stage: Stage, done: int, total: int) -> None:
            self.call_from_thread(self._stage, stage, done, total)

        try:
            if workers:
                from planning.coverage.ray_tiles import RayTiles

                with RayTiles(workers) as engine:
                    plan = plan_coverage(self.city, area, interval, uavs, params, progress, engine)
                self.call_from_thread(self.log_event, f"coverage in tiles: {plan.notes['tiles']}")
            else:
                plan = plan_coverage(self.city, area, interval, uavs, params, progress=progress)
        except Exception as exc:
            self.call_from_thread(self._plan_failed, str(exc))
            return
        self.call_from_thread(self._show_coverage, plan)

    def _stage(self, stage: Stage, done: int, total: int) -> None:
        """The bar runs over the whole plan; a tiled stage counts its tiles in the text."""
        stages = len(Stage)
        self.query_one("#progress", ProgressBar).update(
            total=stages, progress=stage.number - 1 + (done / total if total else 1)
        )
        unit = "tours" if stage is Stage.PATHS else "tiles"
        tiles = f", {done}/{total} {unit}" if total > 1 else ""
        self.query_one("#plan-status", Static).update(
            f"coverage: {stage.label} ({stage.number}/{stages}{tiles})"
        )

    def _show_coverage(self, plan) -> None:
        self.coverage_plan = plan
        missions = self._coverage_missions() if plan.uavs else []
        if missions:
            self.planned_mission = missions[0]["mission"]
            self.query_one(MissionPane).show(self.planned_mission, "UAV 1 coverage mission")
        self.scene.paths_m = [u.loop.samples_m for u in plan.uavs]
        views = [vp for u in plan.uavs for vp in u.vantage_points]
        self.scene.views_m = np.array([v.position_m for v in views]) if views else np.zeros((0, 3))
        self.scene.view_dirs_m = (
            np.array([[v.position_m, v.position_m + 15.0 * np.asarray(v.view_dir)] for v in views])
            if views
            else np.zeros((0, 2, 3))
        )
        self.query_one(MapCanvas).redraw()
        table = self.query_one("#results", DataTable)
        table.clear()
        for i, u in enumerate(plan.uavs, 1):
            ok = "within limits" if u.loop.check.ok else "LIMITS NOT MET"
            table.add_row(str(i), "UAV loop", f"{len(u.vantage_points)} photos", f"{u.length_m:.0f} m, {ok}")
        self.query_one("#plan-status", Static).update(
            f"coverage {plan.coverage_fraction:.1%} of {int(plan.reachable.sum())} points, "
            f"{plan.timing_s.get('total', 0):.1f} s"
        )
        self.log_event(f"coverage plan: {plan.coverage_fraction:.1%}, {len(plan.uavs)} UAVs")

    def _coverage_missions(self):
        from missions.builders import coverage_missions

        turn = self.coverage_params.uav.turn_radius_min_m
        return coverage_missions(self.coverage_plan, self.city.frame, self.coverage_area, [], turn).per_uav

    def action_export(self) -> None:
        from missions.formats.files import write_mission_file
        from missions.formats.geo_export import write_kml

        self.out_dir.mkdir(parents=True, exist_ok=True)
        written = []
        if self.coverage_plan is None:
            if self.planned_mission is None:
                self.notify("plan perches (P) or coverage (C) first", severity="warning")
                return
            for ext in ("plan", "waypoints"):  # the copter mission to perch 1
                written.append(
                    write_mission_file(
                        self.out_dir / f"perch.{ext}", {"mission": self.planned_mission}, Autopilot.ARDUPILOT
                    )
                )
            written.append(write_kml(self.out_dir / "perch.kml", self.planned_mission))
            self.log_event("exported " + ", ".join(str(p) for p in written))
            return
        for i, m in enumerate(self._coverage_missions(), 1):
            for ext in ("plan", "waypoints"):
                written.append(
                    write_mission_file(self.out_dir / f"uav{i}.{ext}", m, Autopilot.ARDUPILOT, "plane")
                )
            written.append(write_kml(self.out_dir / f"uav{i}.kml", m["mission"]))
        self.log_event("exported " + ", ".join(str(p) for p in written))
        self.notify(f"{len(written)} files in {self.out_dir}")

    def action_upload_coverage(self) -> None:
        if self.coverage_plan is None:
            self.notify("plan coverage first (C)", severity="warning")
            return
        self.query_one("#plan-status", Static).update("uploading to two simulated planes...")
        self._upload_coverage(self._coverage_missions())

    @work(thread=True, exclusive=True, group="upload")
    def _upload_coverage(self, missions) -> None:
        from gcs.sim.config import SimConfig
        from gcs.sim.in_process import start_simulated

        results = []
        for i, m in enumerate(missions):
            config = SimConfig(vehicle="plane", autopilot=Autopilot.PX4 if i % 2 else Autopilot.ARDUPILOT)
            with start_simulated(self.city, config, system_id=10 + i) as s:
                for kind in ("mission", "fence"):
                    r = s.vehicle.upload(m[kind])
                    results.append({"uav": i + 1, "type": kind, "items": r.items, "verified": r.verified})
        self.call_from_thread(self._uploaded, results)

    def _uploaded(self, results: list[dict]) -> None:
        self.uploads = results
        ok = all(r["verified"] for r in results)
        self.query_one("#plan-status", Static).update(
            f"uploaded {len(results)} transfers to simulated planes, "
            + ("all verified" if ok else "NOT all verified")
        )
        for r in results:
            self.log_event(f"upload UAV {r['uav']} {r['type']}: {r['items']} items, verified {r['verified']}")

    # --- the vehicle -----------------------------------------------------------------------
    def _poll_vehicles(self) -> None:
        """Status texts into the log, and every vehicle onto the map (through the best
        frame estimate known: the procedure's match for the copter flying it)."""
        from missions.procedures.frame_estimate import FrameEstimate

        for sess in self.sessions:
            st = sess.vehicle.state
            sysid = st.system_id
            seen = self._texts_seen.get(sysid, 0)
            texts = st.status_texts
            for t in texts[seen:] if len(texts) >= seen else texts:
                self.log_event(f"[cyan]vehicle {sysid}:[/] {t}")
            self._texts_seen[sysid] = len(texts)
            if self.spec is None or not all(np.isfinite(st.local_ned_m)):
                continue
            flying = self.procedure is not None and sess.vehicle is self.vehicle
            frame = self.procedure.frame if flying else FrameEstimate.nominal(self._home())
            n, e, d = st.local_ned_m
            xy = frame.to_map(np.array([e, n, -d]))[:2]
            trail = self._trails.setdefault(sysid, [])
            trail.append((float(xy[0]), float(xy[1])))
            del trail[:-200]
            heading = (st.yaw_deg - frame.yaw_deg) % 360 if np.isfinite(st.yaw_deg) else 0.0
            self.scene.vehicles[sysid] = VehicleMark((float(xy[0]), float(xy[1])), heading, str(sysid), trail)
        for canvas in self.query(MapCanvas):  # none while the app shuts down
            canvas.redraw()

    def _home(self):
        """Where the procedure's vehicle stands, in the map frame (found once)."""
        if self._home_m is None:
            self._home_m = self.spec.home_map_m(self.city)
        return self._home_m

    def action_vehicle(self, what: str) -> None:
        if self.vehicle is None:
            self.notify("no vehicle connected", severity="warning")
            return
        question = {
            "arm": "Arm the motors?",
            "takeoff": "Take off to 10 m?",
            "hold": "Hold position?",
            "rtl": "Return to launch?",
            "land": "Land where it is?",
        }[what]

        def answered(yes: bool | None) -> None:
            if yes:
                self._vehicle_command(what)

        self.push_screen(ConfirmScreen(question), answered)

    def action_connect(self) -> None:
        self.push_screen(ConnectScreen(), lambda url: url and self._connect(url))

    @work(thread=True, group="connect")
    def _connect(self, url: str) -> None:
        from gcs.vehicle import Vehicle

        self.call_from_thread(self.log_event, f"connecting to {url}...")
        try:
            from gcs.tlog import new_log_path

            tlog = new_log_path("tui") if self.record_tlog else None
            session = ConnectedVehicle(Vehicle.connect(url, signing_key=self.signing_key, tlog_path=tlog))
            if tlog is not None:
                self.call_from_thread(self.log_event, f"telemetry log {tlog}")
        except Exception as exc:
            self.call_from_thread(self.log_event, f"[red]could not connect to {url}:[/] {exc}")
            return
        self._owned.append(session)
        self.call_from_thread(self._add_session, session, url)

    def action_start_sim(self) -> None:
        """A GPS-denied simulated copter at the procedure's home, in-process."""
        from gcs.sim.config import SimConfig
        from gcs.sim.in_process import start_simulated

        if self.spec is None:
            return
        home = self._home()
        sysid = 1 + max((s.vehicle.info.system_id for s in self.sessions), default=0)
        config = SimConfig(gps_denied=True, home_map_m=(float(home[0]), float(home[1])))
        session = start_simulated(self.city, config, system_id=sysid)
        self._owned.append(session)
        self._add_session(session, f"simulator {sysid}")

    def _add_session(self, session, label: str) -> None:
        i = len(self.sessions)
        self.sessions.append(session)
        if self.vehicle is None:
            self.vehicle, self.session = session.vehicle, session
        for placeholder in self.query("#no-vehicle"):
            placeholder.remove()
        side = VehiclePanel(session.vehicle, id=f"vehicle-summary-{i}", classes="vehicle-summary")
        self.query_one("#side").mount(side)
        panel = VehiclePanel(session.vehicle, id=f"vehicle-panel-{i}", classes="vehicle-panel")
        self.query_one("#vehicle-row").mount(panel)
        if i == 0:
            self.set_interval(0.5, self._poll_vehicles)
        self.log_event(f"connected: {label} (vehicle {session.vehicle.info.system_id})")

    def on_unmount(self) -> None:
        for session in self._owned:
            with contextlib.suppress(Exception):
                session.close()

    def action_mode(self) -> None:
        """Choose a mode from the autopilot's own list; confirm; set it."""
        from gcs import flight_modes

        if self.vehicle is None:
            self.notify("no vehicle connected", severity="warning")
            return
        info = self.vehicle.info
        names = sorted(flight_modes.modes(self.vehicle.autopilot, info.mav_type))

        def picked(name: str | None) -> None:
            if name:
                self.push_screen(
                    ConfirmScreen(f"Switch to {name}?"),
                    lambda yes: yes and self._vehicle_command(f"mode:{name}"),
                )

        self.push_screen(ModeScreen(names), picked)

    @work(thread=True, group="command")
    def _vehicle_command(self, what: str) -> None:
        v = self.vehicle
        try:
            if what == "arm":
                if v.autopilot == Autopilot.ARDUPILOT:
                    v.set_behaviour("guided")
                v.arm()
            elif what == "takeoff":
                v.takeoff(10.0)
            elif what == "hold":
                v.hold()
            elif what == "rtl":
                v.return_to_launch()
            elif what == "land":
                v.set_behaviour("land")
            elif what.startswith("mode:"):
                v.set_mode(what.split(":", 1)[1])
            self.call_from_thread(self.log_event, f"{what}: accepted")
        except Exception as exc:
            self.call_from_thread(self.log_event, f"[red]{what} refused:[/] {exc}")

    # --- perch and stare -------------------------------------------------------------------
    def action_run_procedure(self) -> None:
        if self.vehicle is None or self.spec is None:
            self.notify("perch-and-stare needs a vehicle and a procedure file", severity="warning")
            return
        if self.procedure is not None and self.result is None:
            self.notify("a procedure is already running (x aborts it)", severity="warning")
            return
        target = Poi(self.scene.target_m) if self.scene.target_m is not None else None
        self.result = None
        self.procedure = self.spec.build(
            self.vehicle,
            self.city,
            self.out_dir / "scans",
            self._approve,
            target=target,
            home_map_m=self._home(),
            on_transition=lambda t: self.call_from_thread(self._transition, t),
        )
        self.log_event("[b]perch and stare started[/]")
        self._run_procedure()

    @work(thread=True, exclusive=True, group="procedure")
    def _run_procedure(self) -> None:
        result = self.procedure.run()
        self.call_from_thread(self._finished, result)

    def _transition(self, t) -> None:
        self.log_event(f"[yellow]{t.state}[/] {t.reason}")
        self.sub_title = f"{t.state}: {t.reason[:60]}"
        if t.state.shows_a_verdict and self.procedure.last_check is not None:
            xyz, report = self.procedure.last_check
            self.query_one(CloudView).show(xyz, report, self.city)
            self.query_one("#verdict", Static).update(
                f"{'LAND' if report.land else 'DO NOT LAND'}: {report.reason}"
            )

    def _approve(self, request) -> bool:
        """Called from the procedure's thread: show the modal, wait for the key."""
        done, answer = threading.Event(), []

        def ask() -> None:
            self.action_tab("landing")
            check = self.spec.check
            screen = ApprovalScreen(request, check.match, check.zone)
            self.push_screen(screen, lambda ok: (answer.append(bool(ok)), done.set()))

        self.call_from_thread(ask)
        while not done.wait(0.2):
            if not self.is_running:
                return False
        return answer[0]

    def action_abort(self) -> None:
        if self.procedure is not None and self.result is None:
            self.procedure.cancel()
            self.log_event("[red]abort requested: the vehicle holds[/]")

    def _finished(self, result) -> None:
        self.result = result
        self.log_event(f"[b]{result.outcome.upper()}[/]: {result.reason}")
        self.sub_title = f"{result.outcome}: {result.reason[:60]}"


@dataclass
class ConnectedVehicle:
    """A vehicle on a real link: what ``SimSession`` is for a simulated one."""

    vehicle: object

    def close(self) -> None:
        self.vehicle.close()


class _HelpScreen(ConfirmScreen):
    BINDINGS: ClassVar[list[BindingType]] = [Binding("escape,question_mark,q,n,y", "answer(False)", "Close")]

    def __init__(self) -> None:
        super().__init__(HELP)


def run_tui(
    map_path=None,
    connect: str | None = None,
    sim: bool = False,
    procedure=None,
    speedup: float = 1.0,
    signing_key: bytes | None = None,
    tlog_path=None,
    record_tlog: bool = True,
    forward_urls=(),
    replay_path=None,
) -> int:
    """``tlog_path``: where the ``connect`` session is recorded; ``record_tlog``: whether
    vehicles connected from inside the TUI are; ``replay_path``: a .tlog to watch instead
    of a live vehicle (played at ``speedup``)."""
    from gcs.defaults import DATA_DIR
    from missions.procedures.procedure_file import load_procedure
    from planning.city.load import load_city

    spec = load_procedure(procedure or DATA_DIR / "procedures" / "parliament_house.toml")
    city = load_city(map_path or spec.map_path)
    session = None
    if sim:
        from gcs.sim.config import SimConfig
        from gcs.sim.in_process import start_simulated

        home = spec.home_map_m(city)
        session = start_simulated(
            city, SimConfig(gps_denied=True, speedup=speedup, home_map_m=(float(home[0]), float(home[1])))
        )
    elif replay_path:
        from gcs.replay import ReplaySession

        session = ReplaySession(replay_path, speedup)
    elif connect:
        from gcs.vehicle import Vehicle

        session = ConnectedVehicle(
            Vehicle.connect(connect, signing_key=signing_key, tlog_path=tlog_path, forward_urls=forward_urls)
        )
    try:
        app = VantageApp(city, spec, session, signing_key=signing_key)
        app.record_tlog = record_tlog
        app.run()
    finally:
        if session is not None:
            with contextlib.suppress(Exception):
                session.close()
    return 0
