"""The simulated autopilot: one copter or plane, flown as ArduPilot or PX4 fly, on one link.

``SimVehicle`` runs on its own thread: it reads the link (mission protocol, FTP,
commands, guided targets, the EKF origin, TIMESYNC), steps the flight model in sim time
(``speedup`` times wall time, in physics steps of ``physics_step_s``), checks the world
for touchdown and crashes, runs the stored mission, and streams telemetry
(``gcs.sim.streams``). It answers as three components: the autopilot (1), the camera
(100) and the LiDAR (101), each with its own heartbeat, as a vehicle with a MAVLink
camera does.

What it enforces, as the real autopilots do: arming only in armable modes, a disarm in
flight only when forced, take-off only when armed (ArduCopter: in GUIDED), AUTO only with
a mission, guided targets only in the guided mode, and with a signing key nothing
unsigned but RADIO_STATUS. What it refuses to pretend: a flight into a building is a
crash (reported, disarmed, flying stops), and GPS-denied it flies where its drifted
estimate says, not where the truth is.
"""

from __future__ import annotations

import contextlib
import math
import tempfile
import threading
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from gcs import flight_modes as fm
from gcs.conventions import Autopilot
from gcs.firmware_support import refused_on_upload
from gcs.gcs_failsafe import ARDUCOPTER_ACTIONS, PX4_ACTIONS, LinkLossAction
from gcs.mavlink import mavlink
from gcs.sim.command_server import CommandServer
from gcs.sim.components import CAMERA_COMPONENT, LIDAR_COMPONENT
from gcs.sim.config import SimConfig
from gcs.sim.contact import contact
from gcs.sim.copter import CopterModel
from gcs.sim.estimate import Estimate
from gcs.sim.ftp_server import FtpServer
from gcs.sim.kinematics import Goal, GoalKind, Kinematics
from gcs.sim.legacy_points import LegacyPointStore
from gcs.sim.mission_server import MissionStore
from gcs.sim.mode_logic import ModeLogic
from gcs.sim.param_server import GCS_FAILSAFE_DEFAULT_S, ParamServer, sim_parameters
from gcs.sim.payload import Gimbal, Lidar, Photos
from gcs.sim.plane import PlaneModel
from gcs.sim.signing_gate import SigningGate
from gcs.sim.snapshot import VehicleSnapshot
from gcs.sim.streams import Streams
from gcs.sim.target_frames import TargetFrames
from gcs.sim.world import SimWorld
from missions.airframe import Airframe
from missions.items import MissionItem
from planning.city.model import City

M = mavlink
ARDUCOPTER_UNARMABLE = {"AUTO", "RTL", "SMART_RTL", "AUTO_RTL", "LAND", "BRAKE", "THROW", "AVOID_ADSB"}
# what the simulator flies for each GCS failsafe action (it lands where PX4 would terminate or disarm)
FAILSAFE_BEHAVIOUR = {
    LinkLossAction.HOLD: fm.HOLD,
    LinkLossAction.RTL: fm.RTL,
    LinkLossAction.CONTINUE_MISSION: fm.RTL,  # once out of AUTO
    LinkLossAction.LAND: fm.LAND,
    LinkLossAction.TERMINATE: fm.LAND,
    LinkLossAction.DISARM: fm.LAND,
}


class SimVehicle:
    def __init__(
        self, conn, city: City | None, config: SimConfig | None = None, signing_key: bytes | None = None
    ) -> None:
        """Long because it wires the vehicle's parts (link, estimate, flight model, protocol
        servers, payloads, streams, mode logic) in the order each needs the others."""
        self.goal = Goal(GoalKind.IDLE)
        self.conn = conn
        self.config = cfg = config or SimConfig()
        self.sysid = conn.mav.srcSystem
        self.world = SimWorld(city)
        self.autopilot = cfg.autopilot
        self.mav_type = M.MAV_TYPE_FIXED_WING if cfg.vehicle is Airframe.PLANE else M.MAV_TYPE_QUADROTOR
        self.model = PlaneModel(cfg.plane) if cfg.vehicle is Airframe.PLANE else CopterModel(cfg.copter)
        frame = city.frame if city is not None else _default_frame()
        if cfg.home_map_m is not None:
            hx, hy = cfg.home_map_m
        else:
            bounds = self.world.city.bounds_m if city is not None and len(city) else (0, 0, 0, 0)
            hx, hy = self.world.free_spot_near((bounds[0] + bounds[2]) / 2, (bounds[1] + bounds[3]) / 2)
        home = np.array([hx, hy, self.world.surface_m(hx, hy)])
        self.estimate = Estimate(frame, home, cfg.gps_denied, cfg.drift)
        self.kin = Kinematics(home.copy(), heading_deg=0.0)
        self.gate = SigningGate(conn, signing_key, cfg.accepts_unsigned) if signing_key is not None else None
        self._own_dir = None
        if cfg.files_dir is None:
            self._own_dir = tempfile.TemporaryDirectory(prefix=f"vantage-sim-{self.sysid}-")
            files_dir = Path(self._own_dir.name)
        else:
            files_dir = Path(cfg.files_dir)
            files_dir.mkdir(parents=True, exist_ok=True)
        self.files_dir = files_dir
        # FS_GCS_ENABLE / NAV_DLL_ACT: what a lost GCS makes the vehicle do, and after how long
        self.link_loss_action = LinkLossAction.RTL if cfg.gcs_failsafe_s is not None else LinkLossAction.NONE
        self.gcs_failsafe_s = cfg.gcs_failsafe_s or GCS_FAILSAFE_DEFAULT_S
        self.params = ParamServer(
            conn,
            sim_parameters(
                self.sysid,
                self.model.is_plane,
                cfg.rtl_altitude_m,
                cfg.gcs_failsafe_s,
                cfg.copter.max_speed_m_s,
                px4=cfg.autopilot == Autopilot.PX4,
            ),
            self._param_set,
        )
        self.fence_points = LegacyPointStore(conn, self.params, fence=True)
        self.rally_points = LegacyPointStore(conn, self.params, fence=False)
        self.missions = MissionStore(
            conn,
            cfg.autopilot,
            home=lambda: self.estimate.global_from_map(self.estimate.home_m),
            legacy_fence=cfg.legacy_fence,
            legacy_rally=cfg.legacy_rally,
            refused_commands=(
                refused_on_upload(cfg.firmware_version, cfg.vehicle is Airframe.PLANE)
                if cfg.autopilot == Autopilot.ARDUPILOT
                else frozenset()
            ),
        )
        self.missions.on_mission_changed = self._mission_changed
        self.ftp = FtpServer(conn, files_dir, cfg.autopilot, cfg.ftp_bytes_per_s)
        self.gimbal = Gimbal()
        self.photos = Photos()
        self.lidar = Lidar(self.world, self.estimate, cfg.lidar, files_dir, cfg.lidar_clutter, cfg.seed)
        self.encoders = {c: _encoder(conn, self.sysid, c) for c in (CAMERA_COMPONENT, LIDAR_COMPONENT)}
        self.reached_log: list[int] = []
        self.streams = Streams(
            lambda: VehicleSnapshot.of(self),
            self.send,
            conn.mav,
            self.encoders,
            self.estimate,
            (self.sysid, cfg.autopilot, self.mav_type, self.model.is_plane),
            self.reached_log,
        )
        self.send_lock = threading.Lock()
        self.frames = TargetFrames(self.estimate, self.world, self.kin)
        self.commands = CommandServer(self)
        # flight state
        self.armed = False
        self.sim_time_s = 0.0
        self.modes = ModeLogic(
            cfg.autopilot,
            self.mav_type,
            self.model.is_plane,
            cfg,
            self.estimate,
            self.kin,
            self.missions,
            self.say,
            self.frames.mission_item,
            self._do_item,
            lambda: self.sim_time_s,
        )
        self.landed_at_s: float | None = None
        self.battery_used = 0.0
        self.last_gcs_heartbeat_s = time.monotonic()
        self.failsafe = False
        self.texts: list[tuple[int, str]] = []
        self.rejected_by_signing = 0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    # --- life ------------------------------------------------------------------------------
    def start(self) -> SimVehicle:
        self._thread = threading.Thread(target=self._run, name=f"sim-vehicle-{self.sysid}", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        with contextlib.suppress(Exception):
            self.conn.close()
        if self._own_dir is not None:
            self._own_dir.cleanup()

    def __enter__(self) -> SimVehicle:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def send(self, msg, component: int = 1) -> None:
        enc = self.conn.mav if component == 1 else self.encoders[component]
        with self.send_lock, contextlib.suppress(OSError):
            enc.send(msg)

    def say(self, severity: int, text: str) -> None:
        self.texts.append((severity, text))
        self.send(self.conn.mav.statustext_encode(severity, text[:50].encode()))

    # --- the loop --------------------------------------------------------------------------
    def _run(self) -> None:
        last = time.monotonic()
        while not self._stop.is_set():
            self._read_all()
            now = time.monotonic()
            wall_dt, last = now - last, now
            self._advance(min(wall_dt, 0.5) * self.config.speedup)
            self._gcs_failsafe(now)
            self.missions.tick()
            self.ftp.tick()
            self._scans()
            self.streams.tick(now)
            self.conn.select(0.01)

    def _param_set(self, name: str, value: float) -> None:
        """A parameter the GCS set, applied as ArduPilot applies it: at once."""
        if name in ("RTL_ALT", "ALT_HOLD_RTL"):
            self.modes.rtl_altitude_m = value / 100.0
        elif name in ("FS_GCS_ENABLE", "NAV_DLL_ACT"):
            table = ARDUCOPTER_ACTIONS if name == "FS_GCS_ENABLE" else PX4_ACTIONS
            self.link_loss_action = table.get(int(value), LinkLossAction.RTL)
        elif name in ("FS_GCS_TIMEOUT", "COM_DL_LOSS_T"):
            self.gcs_failsafe_s = value
        elif name == "WPNAV_SPEED" and not self.model.is_plane:
            self.model.params = replace(self.model.params, max_speed_m_s=value / 100.0)

    def _gcs_failsafe(self, now: float) -> None:
        """Without GCS heartbeats for ``gcs_failsafe_s``, an airborne vehicle flying for the
        GCS (auto or guided) does what its failsafe parameter says (``gcs.gcs_failsafe``):
        return, land or hold; ArduCopter's "continue the mission" goes on in AUTO. Where PX4
        would terminate or disarm, the simulator lands."""
        action = self.link_loss_action
        if action is LinkLossAction.NONE or self.failsafe or not self.armed or self.kin.on_ground:
            return
        if now - self.last_gcs_heartbeat_s <= self.gcs_failsafe_s:
            return
        if self.mode.behaviour not in (fm.AUTO, fm.GUIDED, fm.LAND):
            return
        if action is LinkLossAction.CONTINUE_MISSION and self.mode.behaviour == fm.AUTO:
            return
        behaviour = FAILSAFE_BEHAVIOUR.get(action, fm.RTL)
        self.failsafe = True
        self.set_mode(self.modes.standard(behaviour), "GCS lost")
        text = f"GCS failsafe: no heartbeat for {self.gcs_failsafe_s:g} s, {behaviour}"
        self.say(M.MAV_SEVERITY_CRITICAL, text)

    def _read_all(self) -> None:
        for _ in range(500):
            try:
                msg = self.conn.recv_msg()
            except (OSError, ValueError):
                return
            if msg is None:
                return
            self._dispatch(msg)

    def _setup_signing(self, msg) -> None:
        """A new key (all zero: signing off), taken at once as ArduPilot does; no answer."""
        if msg.target_system not in (0, self.sysid):
            return
        key = bytes(msg.secret_key)
        if not any(key) and msg.initial_timestamp == 0:
            self.gate = None
            self.conn.mav.signing.secret_key = None
            return
        self.gate = SigningGate(self.conn, key, self.config.accepts_unsigned)

    def _dispatch(self, msg) -> None:
        """One message from the link to whichever part of the vehicle answers it."""
        kind = msg.get_type()
        if kind == "BAD_DATA":
            if self.gate is not None and self.gate.rejected(msg):
                self.rejected_by_signing += 1
            return
        if self.gate is not None:
            self.gate.accepted(msg)
        if kind == "HEARTBEAT":
            if msg.type == M.MAV_TYPE_GCS:
                self.last_gcs_heartbeat_s = time.monotonic()
                self.failsafe = False
            return
        if kind == "SETUP_SIGNING":
            self._setup_signing(msg)
            return
        if self.missions.handle(msg) or self.ftp.handle(msg) or self.params.handle(msg):
            return
        if self.config.legacy_fence and self.fence_points.handle(msg):
            return
        if self.config.legacy_rally and self.rally_points.handle(msg):
            return
        target = getattr(msg, "target_system", None)
        if target not in (None, 0, self.sysid):
            return
        handler = {
            "COMMAND_LONG": self.commands.on_command_long,
            "COMMAND_INT": self.commands.on_command_int,
            "SET_MODE": self.commands.on_set_mode,
            "SET_POSITION_TARGET_LOCAL_NED": self.commands.on_target_local,
            "SET_POSITION_TARGET_GLOBAL_INT": self.commands.on_target_global,
            "SET_GPS_GLOBAL_ORIGIN": self.commands.on_origin,
            "TIMESYNC": self.streams.on_timesync,
        }.get(kind)
        if handler is not None:
            handler(msg)

    # --- physics ---------------------------------------------------------------------------
    def _advance(self, sim_dt: float) -> None:
        step = self.config.physics_step_s
        while sim_dt > 1e-9:
            dt = min(step, sim_dt)
            sim_dt -= dt
            self.sim_time_s += dt
            self._physics_step(dt)

    def _physics_step(self, dt: float) -> None:
        k = self.kin
        if k.crashed:
            return
        goal = self.modes.goal(self.sim_time_s) if self.armed else Goal(GoalKind.IDLE)
        self.goal = goal  # what NAV_CONTROLLER_OUTPUT reports the distance to
        flying = self.armed and not (k.on_ground and goal.kind == GoalKind.IDLE)
        before = k.position_m.copy()
        surface_before = self.world.surface_m(before[0], before[1])
        face = None
        if self.gimbal.roi_map_m is not None and not self.model.is_plane:
            d = self.gimbal.roi_map_m - k.position_m
            face = math.degrees(math.atan2(d[0], d[1])) % 360
        arrived = self.model.step(k, goal, dt, surface_before, face)
        c = contact(self.world, k, before[2], goal.kind, self.model.is_plane)
        if c.touched_down:
            self.landed_at_s = self.sim_time_s
        if c.crash is not None:
            self.crash(c.crash, c.surface_m)
            return
        self.gimbal.update(k.position_m, k.heading_deg)
        if flying:
            self.battery_used += dt / (self.config.battery_minutes * 60)
            n = self.photos.due(self.sim_time_s, k.distance_m)
            for _ in range(n):
                self.photo_captured()
        if self.armed:
            self.modes.after_step(goal, arrived, self.sim_time_s, self.streams.item_reached)
            settled = (
                self.landed_at_s is not None
                and self.sim_time_s - self.landed_at_s >= self.config.auto_disarm_s
            )
            down = goal.kind in (GoalKind.LAND, GoalKind.IDLE)
            if k.on_ground and settled and k.ground_speed_m_s < 0.05 and down:
                self.disarm("landed")

    def rc_mode_switch(self, name: str) -> None:
        """What a pilot's transmitter does: the mode changes with no MAVLink command seen by
        the GCS (tests take the vehicle over this way). A pilot is on the sticks from now on:
        the throttle is theirs, not at rest."""
        self.modes.pilot_on_sticks = True
        self.set_mode(name, "RC")
        self.say(M.MAV_SEVERITY_INFO, f"RC mode switch: {self.mode.name}")

    def crash(self, what: str, surface_m: float | None = None) -> None:
        """End the flight as a crash does on ArduCopter: stopped, down, disarmed, a CRITICAL
        text. Called on contact; tests call it to crash the vehicle on purpose."""
        k = self.kin
        k.crashed = what
        k.velocity_m_s[:] = 0.0
        k.position_m[2] = self.world.surface_m(*k.position_m[:2]) if surface_m is None else surface_m
        k.on_ground = True
        self.armed = False
        self.say(M.MAV_SEVERITY_CRITICAL, f"Crash: {k.crashed}")

    # --- arming and modes ------------------------------------------------------------------
    @property
    def mode(self) -> fm.FlightMode:
        return self.modes.mode

    def arm(self) -> tuple[int, str]:
        if self.armed:
            return M.MAV_RESULT_ACCEPTED, ""
        if self.kin.crashed:
            return M.MAV_RESULT_FAILED, "Arm: vehicle crashed"
        if (
            self.autopilot == Autopilot.ARDUPILOT
            and not self.model.is_plane
            and self.mode.name in ARDUCOPTER_UNARMABLE
        ):
            return M.MAV_RESULT_FAILED, "Arm: Mode not armable"
        if self.battery_used >= 0.95:
            return M.MAV_RESULT_FAILED, "Arm: battery low"
        self.armed = True
        self.landed_at_s = None
        self.modes.armed()
        self.say(M.MAV_SEVERITY_INFO, "Arming motors")
        self.streams.home_changed()
        return M.MAV_RESULT_ACCEPTED, ""

    def disarm(self, why: str) -> None:
        if self.armed:
            self.armed = False
            self.say(M.MAV_SEVERITY_INFO, f"Disarming motors ({why})")
        self.modes.disarmed()

    def set_mode(self, name: str, why: str, keep_land_target: bool = False) -> tuple[int, str]:
        return self.modes.set_mode(name, why, self.armed, keep_land_target)

    def _mission_changed(self, mission_type: int) -> None:
        self.modes.mission_changed(mission_type, self.armed)

    def _do_item(self, seq: int, item: MissionItem) -> None:
        # params 5 and 6 are a position only in a global frame; otherwise the plain numbers
        x, y = (item.lat_deg, item.lon_deg) if item.is_global else (float(item.x), float(item.y))
        self.commands.execute(item.command, [*item.params(), x, y, item.z], item.frame)

    # --- payload reports -------------------------------------------------------------------
    def photo_captured(self) -> None:
        self.streams.image_captured(CAMERA_COMPONENT, self.photos.taken - 1, "", True)

    def _scans(self) -> None:
        done, errors = self.lidar.finished()
        for scan in done:
            url = f"mftp://[;comp=1]{scan.remote_path}"
            self.streams.image_captured(LIDAR_COMPONENT, scan.index - 1, url, True)
            self.say(M.MAV_SEVERITY_INFO, f"LiDAR scan {scan.index}: {scan.points} points")
        for text in errors:
            self.streams.image_captured(LIDAR_COMPONENT, self.lidar.count - 1, "", False)
            self.say(M.MAV_SEVERITY_ERROR, text)

    # --- for tests and the TUI: the truth --------------------------------------------------
    @property
    def true_position_m(self) -> np.ndarray:
        return self.kin.position_m.copy()


def _default_frame():
    from gcs.defaults import DEFAULT_POI_LAT_LON_ALT
    from planning.geo import LocalFrame

    lat, lon, _ = DEFAULT_POI_LAT_LON_ALT
    return LocalFrame(lat, lon)


def _encoder(conn, sysid: int, component: int):
    """A second component's MAVLink encoder on the vehicle's link."""
    enc = M.MAVLink(conn, srcSystem=sysid, srcComponent=component)
    enc.signing = conn.mav.signing  # one key, one timestamp for all components
    return enc
