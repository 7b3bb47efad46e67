"""The Vehicle tab: one panel per vehicle, connecting to a vehicle by URL and starting a
simulated copter (in this widget's own workers), and the vehicle commands, each asked
first. It owns the sessions it started and stops them when it goes. It posts
``VehicleTab.Connected`` for a new vehicle, and a ``Note`` for what the log should say (a
command accepted or refused, a connection that failed)."""

from __future__ import annotations

import contextlib
import enum
from dataclasses import dataclass

from textual import work
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.message import Message
from textual.widgets import Static

from gcs.heartbeat_margin import heartbeat_margin_warning, sim_speedup
from gcs.tui.modals import ConfirmScreen, ModeScreen
from gcs.tui.note import Note
from gcs.tui.vehicle_panel import VehiclePanel
from missions.autopilot import Autopilot
from missions.behaviour import Behaviour

TAKEOFF_ALT_M = 10.0


class Command(enum.StrEnum):
    """A vehicle command from the keys, with the question asked before it is sent."""

    ARM = "arm"
    TAKEOFF = "takeoff"
    HOLD = "hold"
    RTL = "rtl"
    LAND = "land"

    @property
    def question(self) -> str:
        return {
            Command.ARM: "Arm the motors?",
            Command.TAKEOFF: f"Take off to {TAKEOFF_ALT_M:.0f} m?",
            Command.HOLD: "Hold position?",
            Command.RTL: "Return to launch?",
            Command.LAND: "Land where it is?",
        }[self]


@dataclass
class ConnectedVehicle:
    """A vehicle on a real link: what ``SimSession`` is for a simulated one."""

    vehicle: object

    def close(self) -> None:
        self.vehicle.close()


class VehicleTab(Horizontal):
    class Connected(Message):
        def __init__(self, session, label: str, index: int) -> None:
            super().__init__()
            self.session, self.label, self.index = session, label, index

    def __init__(
        self, sessions: list, signing_key=None, record_tlog: bool = True, link_inbox=None, **kwargs
    ) -> None:
        super().__init__(**kwargs)
        self.link_inbox = link_inbox  # where each link it opens says what the operator must know
        self.sessions = sessions  # the app's list: the first is the one commands go to
        self.signing_key = signing_key
        self.record_tlog = record_tlog  # each vehicle connected here is recorded (gcs.tlog)
        self._owned: list = []  # sessions this tab started, and stops

    @property
    def vehicle(self):
        return self.sessions[0].vehicle if self.sessions else None

    def compose(self) -> ComposeResult:
        for i, sess in enumerate(self.sessions):
            yield VehiclePanel(sess.vehicle, id=f"vehicle-panel-{i}", classes="vehicle-panel")
        if not self.sessions:
            yield Static("no vehicle yet: c connects by URL, S starts a simulator", id="no-vehicle")

    def on_unmount(self) -> None:
        for session in self._owned:
            with contextlib.suppress(Exception):
                session.close()

    # --- vehicles --------------------------------------------------------------------------
    @work(thread=True, group="connect")
    def connect(self, url: str) -> None:
        from gcs.tlog import new_log_path
        from gcs.vehicle import Vehicle

        self.post_message(Note(f"connecting to {url}..."))
        try:
            tlog = new_log_path("tui") if self.record_tlog else None
            session = ConnectedVehicle(
                Vehicle.connect(
                    url,
                    signing_key=self.signing_key,
                    tlog_path=tlog,
                    source_system=self.app.source_system,
                    heartbeat_hz=self.app.heartbeat_hz,
                    **self._notify(),
                )
            )
        except Exception as exc:
            self.post_message(Note(f"[red]could not connect to {url}:[/] {exc}"))
            return
        if tlog is not None:
            self.post_message(Note(f"telemetry log {tlog}"))
        self._owned.append(session)
        self.app.call_from_thread(self.add, session, url)

    def start_sim(self, city, home_map_m) -> None:
        """A GPS-denied simulated copter at ``home_map_m``, in-process."""
        from gcs.sim.config import SimConfig
        from gcs.sim.in_process import start_simulated

        sysid = 1 + max((s.vehicle.info.system_id for s in self.sessions), default=0)
        config = SimConfig(gps_denied=True, home_map_m=(float(home_map_m[0]), float(home_map_m[1])))
        session = start_simulated(city, config, system_id=sysid, **self._notify())
        self._owned.append(session)
        self.add(session, f"simulator {sysid}")

    @work(thread=True, group="failsafe")
    def read_failsafe(self, vehicle) -> None:
        """What the vehicle does by itself if the link goes: the banner names it (read once,
        from its parameters, off the UI thread)."""
        with contextlib.suppress(Exception):  # the release, for the mode list and the Plan tab
            vehicle.firmware()
        try:
            failsafe = vehicle.gcs_failsafe()
        except Exception as exc:
            self.post_message(Note(f"vehicle {vehicle.info.system_id}: GCS failsafe not read ({exc})"))
            return
        self.post_message(Note(f"vehicle {vehicle.info.system_id} on a lost link: {failsafe.describe()}"))
        health = vehicle.link.heartbeat_health()
        if health is not None:
            warning = heartbeat_margin_warning(failsafe, health.period_s, sim_speedup(vehicle))
            if warning:
                self.post_message(Note(f"[b red]vehicle {vehicle.info.system_id}:[/] {warning}"))

    def _notify(self) -> dict:
        return {"notify": self.link_inbox} if self.link_inbox is not None else {}

    def add(self, session, label: str) -> None:
        i = len(self.sessions)
        self.sessions.append(session)
        for placeholder in self.query("#no-vehicle"):
            placeholder.remove()
        self.mount(VehiclePanel(session.vehicle, id=f"vehicle-panel-{i}", classes="vehicle-panel"))
        self.post_message(self.Connected(session, label, i))
        self.read_failsafe(session.vehicle)

    # --- commands --------------------------------------------------------------------------
    def ask(self, command: Command) -> None:
        """Ask first, then send ``command`` to the first vehicle (the app checks there is one)."""
        self.app.push_screen(ConfirmScreen(command.question), lambda yes: yes and self._command(command))

    @work(thread=True, exclusive=True, group="mode-list")
    def pick_mode(self) -> None:
        """Choose a mode from the firmware's own list (its release asked once, in this
        worker: up to 1.5 s on a first ask); confirm; set it."""
        from gcs import flight_modes

        v = self.vehicle
        version = v.firmware() if hasattr(v, "firmware") else None
        names = flight_modes.selectable_modes(v.autopilot, v.info.mav_type, version)
        release = (
            f"{v.autopilot} {'.'.join(map(str, version))}" if version else f"{v.autopilot} (release unknown)"
        )

        def picked(name: str | None) -> None:
            if name:
                self.app.push_screen(
                    ConfirmScreen(f"Switch to {name}?"), lambda yes: yes and self._command(name)
                )

        self.app.call_from_thread(self.app.push_screen, ModeScreen(names, release), picked)

    @work(thread=True, group="command")
    def _command(self, what: Command | str) -> None:
        """A ``Command``, or a flight mode's name."""
        v = self.vehicle
        try:
            if what == Command.ARM:
                if v.autopilot == Autopilot.ARDUPILOT:
                    v.set_behaviour(Behaviour.GUIDED)
                v.arm()
            elif what == Command.TAKEOFF:
                v.takeoff(TAKEOFF_ALT_M)
            elif what == Command.HOLD:
                v.hold()
            elif what == Command.RTL:
                v.return_to_launch()
            elif what == Command.LAND:
                v.set_behaviour(Behaviour.LAND)
            else:
                v.set_mode(what)
            self.post_message(Note(f"{what}: accepted"))
        except Exception as exc:
            self.post_message(Note(f"[red]{what} refused:[/] {exc}"))
