"""``vantage tui``: the operator's terminal UI over the functions the command line uses.

Tabs: Map (buildings by height, overlays, cursor), Plan (perch and coverage, run in
workers, exported as missions), Vehicle (state and actions, each confirmed), Mission,
Parameters, Landing (the scan, the match and the zone verdict) and Log (status texts and
the procedure's transitions). Each tab is a widget that owns its workers; everything that
blocks runs in one, and the UI thread only draws. The approval modal is the only way the
UI commands a descent.
"""

from __future__ import annotations

import contextlib
import time
from functools import partial
from pathlib import Path
from typing import ClassVar

from textual.app import App, ComposeResult, SystemCommand
from textual.binding import Binding, BindingType
from textual.css.query import NoMatches
from textual.widgets import Footer, Header, Input, RichLog, TabbedContent, TabPane, TextArea

from gcs.conventions import Autopilot
from gcs.mavlink import GCS_SYSTEM_ID
from gcs.tui.actions import (
    ACTIONS,
    MapVerb,
    PlanVerb,
    ProcedureVerb,
    Tab,
    VehicleVerb,
    action_of,
    help_text,
)
from gcs.tui.landing_pane import LandingPane
from gcs.tui.link_banner import LinkBanner
from gcs.tui.link_inbox import LinkInbox
from gcs.tui.map_canvas import MapCanvas
from gcs.tui.map_layers import MapScene
from gcs.tui.map_tab import MapTab
from gcs.tui.mission_pane import MissionPane, Transfer
from gcs.tui.modals import ConfirmScreen, ConnectScreen, HelpScreen
from gcs.tui.note import Note
from gcs.tui.params_pane import ParamsPane
from gcs.tui.plan_pane import PlanPane
from gcs.tui.vehicle_tab import Command, ConnectedVehicle, VehicleTab
from planning.perch.target import Poi

# STATUSTEXT by severity, as QGroundControl ranks them: an emergency is not a notice
SEVERITY_STYLE = {
    "EMERGENCY": "b white on red",
    "ALERT": "b white on red",
    "CRITICAL": "b white on red",
    "ERROR": "b red",
    "WARNING": "yellow",
    "NOTICE": "cyan",
    "INFO": "cyan",
    "DEBUG": "dim",
}


class VantageApp(App):
    """Tabs that own their work (``MapTab``, ``PlanPane``, ``VehicleTab``, ``MissionPane``,
    ``ParamsPane``, ``LandingPane``) and post what happened; the app routes the keys' actions
    to them (``gcs.tui.actions``: one table for keys, palette and help) and writes their
    ``Note``s to the log."""

    CSS_PATH = "vantage.tcss"
    TITLE = "Vantage"
    BINDINGS: ClassVar[list[BindingType]] = [
        *(a.binding for a in ACTIONS),
        Binding("escape", "leave_field", "Leave the field (keys work again)", show=True),
    ]

    def __init__(
        self,
        city,
        spec=None,
        session=None,
        out_dir: str | Path = "out/tui",
        more_sessions=(),
        signing_key=None,
        record_tlog: bool = True,
        link_inbox: LinkInbox | None = None,
        source_system: int = GCS_SYSTEM_ID,
        heartbeat_hz: float = 2.0,
    ) -> None:
        """``link_inbox``: where the links opened before the app (``--connect``) say what
        the operator must know; those opened inside it say it there too.
        ``source_system``: this GCS's own id on the links opened inside the app."""
        super().__init__()
        self.signing_key, self.record_tlog = signing_key, record_tlog
        self.link_inbox = link_inbox or LinkInbox()
        self.source_system = source_system
        self.heartbeat_hz = heartbeat_hz  # on the links opened inside the app
        self.city, self.spec = city, spec
        self.sessions = [s for s in (session, *more_sessions) if s is not None]
        self.out_dir = Path(out_dir)
        self.scene = MapScene(city)
        if spec is not None:
            self.scene.target_m = tuple(spec.target(city).centre_m)
        self._home_m = None
        self._texts_seen: dict[int, int] = {}
        self.events: list[str] = []  # what the Log tab shows, as plain text
        self._tabbed: TabbedContent | None = None
        self._polls = 0
        self._modes: dict[int, str] = {}  # each vehicle's last mode, for the log
        self.procedure_title = ""  # the procedure's last state, as its notes gave it
        self._lost_title = ""

    def compose(self) -> ComposeResult:
        yield Header()
        yield LinkBanner(lambda: self.vehicle, id="link-banner")
        with TabbedContent(initial="map", id="tabs"):
            with TabPane("Map m", id="map"):
                yield MapTab(self.city, self.scene, self.sessions, id="map-tab")
            with TabPane("Plan p", id="plan"):
                yield PlanPane(self.city, lambda: self.vehicle, id="plan-pane")
            with TabPane("Vehicle v", id="vehicle"):
                yield VehicleTab(
                    self.sessions, self.signing_key, self.record_tlog, self.link_inbox, id="vehicle-row"
                )
            with TabPane("Mission i", id="mission"):
                yield MissionPane(id="mission-pane")
            with TabPane("Parameters w", id="parameters"):
                yield ParamsPane(id="params-pane")
            with TabPane("Landing l", id="landing"):
                yield LandingPane(self.city, id="landing-pane")
            with TabPane("Log g", id="log"):
                yield RichLog(id="events", markup=True, wrap=True)
        yield Footer()

    def on_mount(self) -> None:
        self._tabbed = self.query_one("#tabs", TabbedContent)
        self.call_after_refresh(self.query_one(MapCanvas).focus)
        if self.sessions:
            self.set_interval(0.5, self._poll_vehicles)
        for sess in self.sessions:
            self.query_one(VehicleTab).read_failsafe(sess.vehicle)
        self.set_interval(0.5, self._drain_link_notes)
        self.log_event("Vantage ready: ? for help")

    def _drain_link_notes(self) -> None:
        for text in self.link_inbox.drain():
            self.log_event(f"[b red]link:[/] {text}")
            self.notify(text, severity="error", timeout=10)

    # --- which keys work where (gcs.tui.actions) ---------------------------------------------
    @property
    def active_tab(self) -> Tab:
        """Read on every binding check (the footer's too): the tabs widget is kept, not queried."""
        tab = self._tabbed
        return Tab(tab.active) if tab is not None and tab.active else Tab.MAP

    def typing(self) -> bool:
        """A text field has the focus: every key is the operator's text."""
        return isinstance(self.focused, Input | TextArea)

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """A single-key action works only on its tabs, and never while a text field has
        the focus; a modal's own keys are its own. False hides it from the footer too."""
        if action == "leave_field":
            return self.typing()
        ours = action_of(action, parameters)
        if ours is None or not self.screen_stack or self.screen is not self.screen_stack[0]:
            return True
        if self.typing():
            return False
        return self.active_tab in ours.tabs

    def action_leave_field(self) -> None:
        self.set_focus(None)
        self._keys_changed()

    def on_descendant_focus(self, _event) -> None:
        self._keys_changed()

    def on_descendant_blur(self, _event) -> None:
        self._keys_changed()

    def on_tabbed_content_tab_activated(self, _event) -> None:
        self._keys_changed()

    def _keys_changed(self) -> None:
        """The footer asks ``check_action`` again (not while the app closes: no screen)."""
        if self.screen_stack:
            self.refresh_bindings()

    def get_system_commands(self, screen):
        """The command palette (ctrl+p) lists every Vantage action beside Textual's own."""
        yield from super().get_system_commands(screen)
        for a in ACTIONS:
            if a.palette:
                run = partial(self.run_action, a.action)
                yield SystemCommand(a.palette, f"Vantage: {a.palette.lower()}", run)

    @property
    def vehicle(self):
        """The vehicle commands, missions and the procedure go to: the first connected."""
        return self.sessions[0].vehicle if self.sessions else None

    def _home(self):
        """Where the procedure's vehicle stands, in the map frame (found once)."""
        if self._home_m is None:
            self._home_m = self.spec.home_map_m(self.city)
        return self._home_m

    def log_event(self, text: str) -> None:
        stamp = time.strftime("%H:%M:%S")
        self.events.append(f"{stamp} {text}")
        for log in self.query("#events").results(RichLog):  # none while the app shuts down
            log.write(f"[dim]{stamp}[/] {text}")

    def on_note(self, note: Note) -> None:
        self.log_event(note.text)
        if note.title is not None:
            self.procedure_title = note.title
            # while the link is lost the title says so first: the procedure's last state is
            # what the GCS last heard, not what the vehicle is doing now
            self.sub_title = self._lost_title or note.title

    def on_link_banner_link_changed(self, message: LinkBanner.LinkChanged) -> None:
        last = f" (last heard: {self.procedure_title})" if self.procedure_title else ""
        self._lost_title = f"LINK LOST{last}" if message.lost else ""
        self.sub_title = self._lost_title or self.procedure_title

    # --- the keys' actions -----------------------------------------------------------------
    def action_tab(self, tab: str) -> None:
        self.query_one("#tabs", TabbedContent).active = tab
        if tab == "map":
            self.query_one(MapCanvas).focus()
        elif tab == "parameters":  # what the operator types there is a parameter's name
            self.query_one("#params-search", Input).focus()

    def action_follow(self) -> None:
        """Centre the map on the commanded vehicle and follow it; again: stop following."""
        tab = self.query_one(MapTab)
        if tab.following is not None:
            tab.follow(None)
            self.notify("no longer following the vehicle")
        elif self._no_vehicle():
            return
        elif tab.follow(self.vehicle.info.system_id):
            tab.canvas.redraw()
            self.notify(f"following vehicle {self.vehicle.info.system_id} (f again stops)")
        else:
            self.notify("the vehicle has no position on the map yet", severity="warning")

    def action_layer(self, name: str) -> None:
        self.query_one(MapTab).toggle(name)

    async def action_quit(self) -> None:
        """Quitting stops this GCS's heartbeat, which the vehicle's failsafe counts as the
        GCS gone: with a vehicle connected it is asked first, naming what that does."""
        if not self.sessions:
            self.exit()
            return
        v = self.vehicle
        failsafe = getattr(v, "failsafe", None)
        then = f" Vehicle {v.info.system_id}'s failsafe: {failsafe.describe()}." if failsafe else ""
        question = ConfirmScreen(f"Quit? The GCS heartbeat stops.{then}")
        self.push_screen(question, lambda yes: yes and self.exit())

    def action_help(self) -> None:
        self.push_screen(HelpScreen(help_text()))

    def action_map(self, verb: str) -> None:
        tab = self.query_one(MapTab)
        tab.mark_target() if MapVerb(verb) == MapVerb.TARGET else tab.mark_hazard()

    def action_plan(self, verb: str) -> None:
        pane, verb = self.query_one(PlanPane), PlanVerb(verb)
        if verb == PlanVerb.PERCH:
            if self.scene.target_m is None:
                self.notify("set a target first (t at the cursor)", severity="warning")
            else:
                pane.plan_perch(Poi(self.scene.target_m))
        elif verb == PlanVerb.COVERAGE:
            pane.plan_coverage(self.query_one(MapTab).view_area())
        elif verb == PlanVerb.UPLOAD:
            question = ConfirmScreen("Start two simulated planes and upload the coverage missions to them?")
            self.push_screen(question, lambda yes: yes and pane.upload_coverage())
        else:
            self._export()

    def action_mission(self, what: str) -> None:
        pane, what = self.query_one(MissionPane), Transfer(what)
        if self._no_vehicle():
            return
        if what == Transfer.UPLOAD and pane.planned is None:
            self.notify("no planned mission: plan perches (P) or coverage (C) first", severity="warning")
        elif what == Transfer.UPLOAD:
            n, sysid = len(pane.planned.items), self.vehicle.info.system_id
            question = ConfirmScreen(f"Replace vehicle {sysid}'s mission with {n} items?")
            self.push_screen(question, lambda yes: yes and pane.transfer(self.vehicle, what))
        elif what == Transfer.CLEAR:
            question = ConfirmScreen("Clear the vehicle's mission?")
            self.push_screen(question, lambda yes: yes and pane.transfer(self.vehicle, what))
        else:
            pane.transfer(self.vehicle, what)

    def action_fetch_params(self) -> None:
        if not self._no_vehicle():
            self.action_tab("parameters")
            self.query_one(ParamsPane).fetch(self.vehicle)

    def action_vehicle(self, verb: str) -> None:
        tab, verb = self.query_one(VehicleTab), VehicleVerb(verb)
        if verb not in (VehicleVerb.CONNECT, VehicleVerb.SIMULATOR) and self._no_vehicle():
            return
        if verb == VehicleVerb.MODE:
            tab.pick_mode()
        elif verb == VehicleVerb.CONNECT:
            self.push_screen(ConnectScreen(), lambda url: url and tab.connect(url))
        elif verb == VehicleVerb.SIMULATOR:
            if self.spec is not None:
                question = ConfirmScreen("Start a simulated copter at the procedure's home?")
                self.push_screen(question, lambda yes: yes and tab.start_sim(self.city, self._home()))
        else:
            tab.ask(Command(verb))

    def action_procedure(self, verb: str) -> None:
        pane = self.query_one(LandingPane)
        if ProcedureVerb(verb) == ProcedureVerb.ABORT:
            if pane.abort():
                self.log_event("[red]abort requested: the vehicle holds[/]")
        elif self.vehicle is None or self.spec is None:
            self.notify("perch-and-stare needs a vehicle and a procedure file", severity="warning")
        elif pane.running:
            self.notify("a procedure is already running (x aborts it)", severity="warning")
        else:
            target = Poi(self.scene.target_m) if self.scene.target_m is not None else None
            question = ConfirmScreen(
                f"Run perch-and-stare on vehicle {self.vehicle.info.system_id}? It takes off, flies to"
                " perch 1 and scans; the descent waits for your approval."
            )

            def run(yes: bool) -> None:
                if yes:
                    vehicle = self.vehicle
                    tlog = vehicle.link.tlog.path if getattr(vehicle.link, "tlog", None) else None
                    pane.run(
                        self.spec, vehicle, self.out_dir, target, self._home(), tlog, self._truth_of(vehicle)
                    )
                    self.log_event("[b]perch and stare started[/]")

            self.push_screen(question, run)

    def _truth_of(self, vehicle):
        """Where ``vehicle`` truly is (map frame), where a simulator flies it; else None."""
        for sess in self.sessions:
            sim = getattr(sess, "sim", None)
            if sess.vehicle is vehicle and sim is not None:
                return lambda: tuple(float(v) for v in sim.true_position_m)
        return None

    def _no_vehicle(self) -> bool:
        if self.vehicle is None:
            self.notify("no vehicle connected: c connects by URL, S starts a simulator", severity="warning")
        return self.vehicle is None

    def _export(self) -> None:
        """The coverage missions as files, or else the copter mission to perch 1."""
        from missions.airframe import Airframe
        from missions.formats.files import write_mission_file
        from missions.formats.geo_export import write_kml

        planned = self.query_one(MissionPane).planned
        coverage = self.query_one(PlanPane).coverage_missions()
        named = [(f"uav{i}", m, Airframe.PLANE) for i, m in enumerate(coverage, 1)]
        if not named and planned is not None:
            named = [("perch", {"mission": planned}, Airframe.COPTER)]
        if not named:
            self.notify("plan perches (P) or coverage (C) first", severity="warning")
            return
        self.out_dir.mkdir(parents=True, exist_ok=True)
        written = []
        for name, m, vehicle in named:
            for ext in ("plan", "waypoints"):
                written.append(
                    write_mission_file(self.out_dir / f"{name}.{ext}", m, Autopilot.ARDUPILOT, vehicle)
                )
            written.append(write_kml(self.out_dir / f"{name}.kml", m["mission"]))
        self.log_event("exported " + ", ".join(str(p) for p in written))
        self.notify(f"{len(written)} files in {self.out_dir}")

    # --- what the tabs post ----------------------------------------------------------------
    def on_plan_pane_perches_planned(self, message: PlanPane.PerchesPlanned) -> None:
        from missions.procedures.perch_mission import perch_leg

        plan = message.plan
        self.scene.perches_m = [p.position_m for p in plan.perches]
        self.scene.perch_edges_m = plan.feasible_edges_m
        self.query_one(MapCanvas).redraw()
        self.log_event(f"perch plan: {len(plan.perches)} perches")
        if self.spec is None or not plan.perches:
            return
        # the copter mission to the first perch, as the procedure would upload it
        p, proc = plan.perches[0], self.spec.procedure
        roof = float(self.city.top_m[p.building_index])
        try:
            leg = perch_leg(self.city, self._home(), p.position_m, roof, proc.scan_height_m, proc.corridor_m,
                            proc.transit_margin_m, proc.max_altitude_m)  # fmt: skip
        except Exception as exc:
            self.log_event(f"[red]no mission to the perch:[/] {exc}")
            return
        self.query_one(MissionPane).show_plan(leg.mission, "copter mission to perch 1")

    def on_plan_pane_coverage_planned(self, message: PlanPane.CoveragePlanned) -> None:
        plan, pane = message.plan, self.query_one(PlanPane)
        missions = pane.coverage_missions()
        if missions:
            self.query_one(MissionPane).show_plan(missions[0]["mission"], "UAV 1 coverage mission")
        self.scene.paths_m = [u.loop.samples_m for u in plan.uavs]
        self.scene.views_m, self.scene.view_dirs_m = pane.coverage_views()
        self.query_one(MapCanvas).redraw()
        self.log_event(f"coverage plan: {plan.coverage_fraction:.1%}, {len(plan.uavs)} UAVs")

    def on_params_pane_changed(self, event: ParamsPane.Changed) -> None:
        self.log_event(f"parameter {event.name}: {event.before:g} -> {event.after:g} (confirmed)")

    def on_vehicle_tab_connected(self, message: VehicleTab.Connected) -> None:
        vehicle = message.session.vehicle
        self.query_one(MapTab).add_summary(vehicle, message.index)
        if message.index == 0:
            self.set_interval(0.5, self._poll_vehicles)
        self.log_event(f"connected: {message.label} (vehicle {vehicle.info.system_id})")

    def _poll_vehicles(self) -> None:
        """Status texts into the log, and every vehicle onto the map (through the best
        frame estimate known: the procedure's match for the copter flying it). While the
        app shuts down its widgets go one by one: a poll that finds one gone stops there."""
        with contextlib.suppress(NoMatches):
            self._poll_vehicles_now()

    def _poll_vehicles_now(self) -> None:
        from missions.procedures.frame_estimate import FrameEstimate

        tabs, landing = self.query(MapTab), self.query(LandingPane)
        if not tabs or not landing:  # the app is shutting down
            return
        procedure = landing.first().procedure
        self._polls += 1
        for sess in self.sessions:
            if self._polls % 4 == 1:  # a TIMESYNC every 2 s: the panel's round-trip time
                with contextlib.suppress(Exception):
                    sess.vehicle.telemetry.ping()
            st = sess.vehicle.state
            seen, texts = self._texts_seen.get(st.system_id, 0), st.status_texts
            for t in texts[seen:] if len(texts) >= seen else texts:
                style = SEVERITY_STYLE.get(t.split(":", 1)[0], "cyan")
                self.log_event(f"[{style}]vehicle {st.system_id}: {t}[/]")
            self._texts_seen[st.system_id] = len(texts)
            before = self._modes.get(st.system_id)
            mode = st.mode_label
            if st.autopilot is not None and mode != before:
                if before is not None:  # the autopilot's own changes too (a failsafe's RTL, LAND)
                    self.log_event(f"[b]vehicle {st.system_id}: mode {before} -> {mode}[/]")
                self._modes[st.system_id] = mode
            if self.spec is not None:
                flying = procedure is not None and sess.vehicle is self.vehicle
                tabs.first().show_vehicle(
                    st, procedure.frame if flying else FrameEstimate.nominal(self._home())
                )
        tabs.first().canvas.redraw()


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
    source_system: int = GCS_SYSTEM_ID,
    heartbeat_hz: float = 2.0,
) -> int:
    """``tlog_path``: where the ``connect`` session is recorded; ``record_tlog``: whether
    vehicles connected from inside the TUI are; ``replay_path``: a .tlog to watch instead
    of a live vehicle (played at ``speedup``)."""
    from gcs.defaults import DATA_DIR
    from missions.procedures.procedure_file import load_procedure
    from planning.city.load import load_city

    spec = load_procedure(procedure or DATA_DIR / "procedures" / "parliament_house.toml")
    city = load_city(map_path or spec.map_path)
    inbox = LinkInbox()  # what the links say goes to the log, never to the terminal under the UI
    session = None
    if sim:
        from gcs.sim.config import SimConfig
        from gcs.sim.in_process import start_simulated

        home = spec.home_map_m(city)
        session = start_simulated(
            city,
            SimConfig(gps_denied=True, speedup=speedup, home_map_m=(float(home[0]), float(home[1]))),
            notify=inbox,
        )
    elif replay_path:
        from gcs.replay import ReplaySession

        session = ReplaySession(replay_path, speedup)
    elif connect:
        from gcs.vehicle import Vehicle

        session = ConnectedVehicle(
            Vehicle.connect(
                connect,
                signing_key=signing_key,
                tlog_path=tlog_path,
                forward_urls=forward_urls,
                notify=inbox,
                source_system=source_system,
                heartbeat_hz=heartbeat_hz,
            )
        )
    try:
        VantageApp(
            city, spec, session, signing_key=signing_key, record_tlog=record_tlog, link_inbox=inbox
        ).run()
    finally:
        if session is not None:
            with contextlib.suppress(Exception):
                session.close()
    return 0
