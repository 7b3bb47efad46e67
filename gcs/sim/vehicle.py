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
from gcs.sim.components import (
    CAMERA_COMPONENT,
    LIDAR_COMPONENT,
    send_autopilot_version,
)
from gcs.sim.config import SimConfig
from gcs.sim.copter import CopterModel
from gcs.sim.estimate import Estimate
from gcs.sim.ftp_server import FtpServer
from gcs.sim.kinematics import Goal, Kinematics
from gcs.sim.legacy_points import LegacyPointStore
from gcs.sim.mission_runner import MissionRunner
from gcs.sim.mission_server import MissionStore
from gcs.sim.param_server import GCS_FAILSAFE_DEFAULT_S, ParamServer, sim_parameters
from gcs.sim.payload import Gimbal, Lidar, Photos
from gcs.sim.plane import PlaneModel
from gcs.sim.signing_gate import SigningGate
from gcs.sim.streams import Streams
from gcs.sim.world import TOUCHDOWN_MAX_DESCENT_M_S, TOUCHDOWN_MAX_GROUND_SPEED_M_S, SimWorld
from missions.items import MissionItem
from planning.city.model import City

M = mavlink
FORCE_MAGIC = 21196
ARDUCOPTER_UNARMABLE = {"AUTO", "RTL", "SMART_RTL", "AUTO_RTL", "LAND", "BRAKE", "THROW", "AVOID_ADSB"}
LOCAL_FRAMES = {M.MAV_FRAME_LOCAL_NED, M.MAV_FRAME_LOCAL_OFFSET_NED, M.MAV_FRAME_BODY_OFFSET_NED}
GLOBAL_RELATIVE = {M.MAV_FRAME_GLOBAL_RELATIVE_ALT, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT}
GLOBAL_TERRAIN = {M.MAV_FRAME_GLOBAL_TERRAIN_ALT, M.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT}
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
        self.conn = conn
        self.config = cfg = config or SimConfig()
        self.sysid = conn.mav.srcSystem
        self.world = SimWorld(city)
        self.autopilot = cfg.autopilot
        self.mav_type = M.MAV_TYPE_FIXED_WING if cfg.vehicle == "plane" else M.MAV_TYPE_QUADROTOR
        self.model = PlaneModel(cfg.plane) if cfg.vehicle == "plane" else CopterModel(cfg.copter)
        frame = city.frame if city is not None else _default_frame()
        if cfg.home_map_m is not None:
            hx, hy = cfg.home_map_m
        else:
            bounds = self.world.city.bounds_m if city is not None and len(city) else (0, 0, 0, 0)
            hx, hy = self.world.free_spot_near((bounds[0] + bounds[2]) / 2, (bounds[1] + bounds[3]) / 2)
        home = np.array([hx, hy, self.world.surface_m(hx, hy)])
        self.estimate = Estimate(frame, home, cfg.gps_denied, cfg.drift)
        self.kin = Kinematics(home.copy(), heading_deg=0.0)
        self.gate = SigningGate(conn, signing_key) if signing_key is not None else None
        self._own_dir = None
        if cfg.files_dir is None:
            self._own_dir = tempfile.TemporaryDirectory(prefix=f"vantage-sim-{self.sysid}-")
            files_dir = Path(self._own_dir.name)
        else:
            files_dir = Path(cfg.files_dir)
            files_dir.mkdir(parents=True, exist_ok=True)
        self.files_dir = files_dir
        self.rtl_altitude_m = cfg.rtl_altitude_m  # RTL_ALT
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
            home=self._home_global,
            legacy_fence=cfg.legacy_fence,
            legacy_rally=cfg.legacy_rally,
            refused_commands=(
                refused_on_upload(cfg.firmware_version, cfg.vehicle == "plane")
                if cfg.autopilot == Autopilot.ARDUPILOT
                else frozenset()
            ),
        )
        self.missions.on_mission_changed = self._mission_changed
        self.ftp = FtpServer(conn, files_dir, cfg.autopilot, cfg.ftp_bytes_per_s)
        self.gimbal = Gimbal()
        self.photos = Photos()
        self.lidar = Lidar(self.world, self.estimate, cfg.lidar, files_dir, cfg.lidar_clutter, cfg.seed)
        self.encoders = {c: self._encoder(c) for c in (CAMERA_COMPONENT, LIDAR_COMPONENT)}
        self.streams = Streams(self)
        self._send_lock = threading.Lock()
        # flight state
        self.armed = False
        self.mode = fm.mode_named(cfg.autopilot, self.mav_type, self._initial_mode())
        self.sim_time_s = 0.0
        self.hold_point: np.ndarray = home.copy()
        self.pilot_on_sticks = False  # an RC mode switch puts one there
        self.guided_target: np.ndarray | None = None
        self.guided_speed: float | None = None
        self.guided_yaw_deg: float | None = None  # compass heading (map) a guided target asks for
        self.land_target: np.ndarray | None = None
        self.takeoff_alt_m: float | None = None
        self.rtl_phase = ""
        self.rtl_alt_m = home[2] + cfg.rtl_altitude_m
        self.runner: MissionRunner | None = None
        self.landed_at_s: float | None = None
        self.speed_override: float | None = None
        self.battery_used = 0.0
        self.last_gcs_heartbeat_s = time.monotonic()
        self.failsafe = False
        self.texts: list[tuple[int, str]] = []
        self.reached_log: list[int] = []
        self.rejected_by_signing = 0
        self._retry = False  # the command being handled is a retry (confirmation > 0)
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

    def _initial_mode(self) -> str:
        if self.autopilot == Autopilot.PX4:
            return "LOITER"
        return "MANUAL" if self.model.is_plane else "STABILIZE"

    def _encoder(self, component: int):
        enc = M.MAVLink(self.conn, srcSystem=self.sysid, srcComponent=component)
        enc.signing = self.conn.mav.signing  # one key, one timestamp for all components
        return enc

    def send(self, msg, component: int = 1) -> None:
        enc = self.conn.mav if component == 1 else self.encoders[component]
        with self._send_lock, contextlib.suppress(OSError):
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
            self.rtl_altitude_m = value / 100.0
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
        self._set_mode(fm.standard_mode_name(self.autopilot, self.mav_type, behaviour), "GCS lost")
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

    def _dispatch(self, msg) -> None:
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
            "COMMAND_LONG": self._on_command_long,
            "COMMAND_INT": self._on_command_int,
            "SET_MODE": self._on_set_mode,
            "SET_POSITION_TARGET_LOCAL_NED": self._on_target_local,
            "SET_POSITION_TARGET_GLOBAL_INT": self._on_target_global,
            "SET_GPS_GLOBAL_ORIGIN": self._on_origin,
            "TIMESYNC": self._on_timesync,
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
        goal = self._goal() if self.armed else Goal("idle")
        flying = self.armed and not (k.on_ground and goal.kind == "idle")
        before = k.position_m.copy()
        surface_before = self.world.surface_m(before[0], before[1])
        face = None
        if self.gimbal.roi_map_m is not None and not self.model.is_plane:
            d = self.gimbal.roi_map_m - k.position_m
            face = math.degrees(math.atan2(d[0], d[1])) % 360
        arrived = self.model.step(k, goal, dt, surface_before, face)
        self._contact(before, surface_before, goal)
        if k.crashed:
            return
        self.gimbal.update(k.position_m, k.heading_deg)
        if flying:
            self.battery_used += dt / (self.config.battery_minutes * 60)
            n = self.photos.due(self.sim_time_s, k.distance_m)
            for _ in range(n):
                self._photo_captured()
        if self.armed:
            self._after_step(goal, arrived)

    def _contact(self, before: np.ndarray, surface_before: float, goal: Goal) -> None:
        """Touch down when coming down gently from above; anything else into a surface is a crash."""
        k = self.kin
        x, y, z = k.position_m
        surface = self.world.surface_m(x, y)
        if z > surface:
            return
        descent = -k.velocity_m_s[2]
        gentle = descent <= TOUCHDOWN_MAX_DESCENT_M_S and k.ground_speed_m_s <= TOUCHDOWN_MAX_GROUND_SPEED_M_S
        if self.model.is_plane:
            gentle = goal.kind == "land" and descent <= TOUCHDOWN_MAX_DESCENT_M_S
        from_above = before[2] >= surface - 0.05
        if k.on_ground or (gentle and from_above):
            k.position_m[2] = surface
            k.velocity_m_s[2] = 0.0
            if not self.model.is_plane:
                k.velocity_m_s[:] = 0.0
            if not k.on_ground:
                k.on_ground = True
                self.landed_at_s = self.sim_time_s
            return
        i = self.world.building_under(x, y)
        what = f"building {self.world.building_name(i)}" if i is not None and surface > 0.5 else "the ground"
        self.crash(f"hit {what} at ({x:.1f}, {y:.1f}, {z:.1f}) m at {k.ground_speed_m_s:.1f} m/s", surface)

    def rc_mode_switch(self, name: str) -> None:
        """What a pilot's transmitter does: the mode changes with no MAVLink command seen by
        the GCS (tests take the vehicle over this way). A pilot is on the sticks from now on:
        the throttle is theirs, not at rest."""
        self.pilot_on_sticks = True
        self._set_mode(name, "RC")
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

    def _goal(self) -> Goal:
        k, b = self.kin, self.mode.behaviour
        if b == fm.AUTO and self.runner is not None:
            goal = self.runner.goal(k, self.sim_time_s)
            if k.on_ground and goal.kind == "goto" and not self.model.is_plane:
                # climb first when a mission starts on the ground without a take-off item
                return Goal("takeoff", (k.position_m[0], k.position_m[1], goal.target_m[2]))
            return self._with_speed(goal)
        if b in (fm.GUIDED, fm.TAKEOFF):
            if self.takeoff_alt_m is not None:
                return Goal("takeoff", (k.position_m[0], k.position_m[1], self.takeoff_alt_m))
            if self.guided_target is not None:
                return Goal(
                    "hover",
                    tuple(self.guided_target),
                    speed_m_s=self.guided_speed,
                    yaw_deg=self.guided_yaw_deg,
                )
            return Goal("idle") if k.on_ground else Goal("hover", tuple(self.hold_point))
        if b == fm.LAND:
            return Goal("land", tuple(self.land_target if self.land_target is not None else k.position_m))
        if b == fm.RTL:
            return self._rtl_goal()
        if k.on_ground:
            return Goal("idle")
        if self._sinking_on_the_sticks():
            return Goal("land", tuple(k.position_m))
        return Goal("hover", tuple(self.hold_point), radius_m=self.config.plane.loiter_radius_m)

    def _sinking_on_the_sticks(self) -> bool:
        """An ArduCopter pilot mode with the throttle stick at its minimum (SITL's RC3 at
        rest, ``SimConfig.throttle_stick_low``) descends and lands."""
        return (
            self.config.throttle_stick_low
            and not self.pilot_on_sticks
            and self.autopilot == Autopilot.ARDUPILOT
            and not self.model.is_plane
            and self.mode.name in fm.ARDUCOPTER_PILOT_MODES
        )

    def _with_speed(self, goal: Goal) -> Goal:
        if self.speed_override is None or goal.kind not in ("goto", "hover"):
            return goal
        return Goal(goal.kind, goal.target_m, self.speed_override, goal.radius_m, goal.yaw_deg)

    def _rtl_goal(self) -> Goal:
        k, home = self.kin, self.estimate.home_m
        if self.model.is_plane:
            return Goal("loiter", (home[0], home[1], home[2] + self.rtl_altitude_m), radius_m=60.0)
        if self.rtl_phase == "climb":
            return Goal("takeoff", (k.position_m[0], k.position_m[1], self.rtl_alt_m))
        if self.rtl_phase == "return":
            return Goal("goto", (home[0], home[1], self.rtl_alt_m))
        return Goal("land", (home[0], home[1], home[2]))

    def _after_step(self, goal: Goal, arrived: bool) -> None:
        k, b = self.kin, self.mode.behaviour
        if b == fm.AUTO and self.runner is not None:
            seq = self.runner.update(k, arrived, self.sim_time_s, self.config.physics_step_s)
            if seq is not None:
                self.reached_log.append(seq)
                self.send(self.conn.mav.mission_item_reached_encode(seq))
            if self.runner.wants_rtl:
                self.runner.wants_rtl = False
                self._set_mode(fm.standard_mode_name(self.autopilot, self.mav_type, fm.RTL), "mission RTL")
        elif b == fm.RTL and not self.model.is_plane:
            if self.rtl_phase == "climb" and arrived:
                self.rtl_phase = "return"
            elif self.rtl_phase == "return" and arrived:
                self.rtl_phase = "land"
        elif goal.kind == "takeoff" and arrived:
            self.takeoff_alt_m = None
            if b == fm.TAKEOFF:  # PX4 and ArduPlane hold after their take-off mode
                self.hold_point = k.position_m.copy()
                self._set_mode(fm.standard_mode_name(self.autopilot, self.mav_type, fm.HOLD), "take-off done")
            else:
                self.hold_point = k.position_m.copy()
        settled = (
            self.landed_at_s is not None and self.sim_time_s - self.landed_at_s >= self.config.auto_disarm_s
        )
        if k.on_ground and settled and k.ground_speed_m_s < 0.05 and goal.kind in ("land", "idle"):
            self._disarm("landed")

    # --- arming and modes ------------------------------------------------------------------
    def _arm(self) -> tuple[int, str]:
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
        self.hold_point = self.kin.position_m.copy()
        self.say(M.MAV_SEVERITY_INFO, "Arming motors")
        self.streams.home_changed()
        return M.MAV_RESULT_ACCEPTED, ""

    def _disarm(self, why: str) -> None:
        if self.armed:
            self.armed = False
            self.say(M.MAV_SEVERITY_INFO, f"Disarming motors ({why})")
        self.takeoff_alt_m = None
        self.guided_target = None

    def _set_mode(self, name: str, why: str) -> tuple[int, str]:
        mode = fm.mode_named(self.autopilot, self.mav_type, name)
        if mode.behaviour == fm.AUTO:
            items = self.missions.missions[0]
            first = 1 if self.autopilot == Autopilot.ARDUPILOT else 0
            if len(items) <= first:
                return M.MAV_RESULT_FAILED, "Mode change failed: no mission"
            if self.runner is None or self.runner.finished or self.mode.behaviour != fm.AUTO:
                self._new_runner(None)
        self.mode = mode
        k = self.kin
        self.hold_point = k.position_m.copy()
        if mode.behaviour == fm.RTL:
            self.rtl_phase = "climb"
            self.rtl_alt_m = max(self.estimate.home_m[2] + self.rtl_altitude_m, k.position_m[2])
        if mode.behaviour == fm.LAND and why != "land at":
            self.land_target = None
        if mode.behaviour != fm.GUIDED:
            self.guided_target, self.guided_yaw_deg = None, None
        if mode.behaviour == fm.TAKEOFF and self.takeoff_alt_m is None and self.armed:
            self.takeoff_alt_m = self.estimate.home_m[2] + (
                self.rtl_altitude_m if self.model.is_plane else 2.5
            )
        self.say(M.MAV_SEVERITY_INFO, f"Mode {mode.name} ({why})")
        return M.MAV_RESULT_ACCEPTED, ""

    def _new_runner(self, start_seq: int | None) -> None:
        first = 1 if self.autopilot == Autopilot.ARDUPILOT else 0
        self.runner = MissionRunner(
            list(self.missions.missions[0]),
            first,
            self._resolve,
            self._do_item,
            lambda text: self.say(M.MAV_SEVERITY_WARNING, text),
            self.model.is_plane,
            start_seq,
            self.config.plane.airspeed_m_s,
        )
        self.runner.start(self.kin, self.sim_time_s)

    def _mission_changed(self, mission_type: int) -> None:
        if mission_type == 0 and self.runner is not None:
            if self.mode.behaviour == fm.AUTO and self.armed:
                self._new_runner(self.runner.current_seq)
            else:
                self.runner = None

    # --- positions -------------------------------------------------------------------------
    def _resolve(self, item: MissionItem) -> np.ndarray | None:
        """Where a mission item's position is, in the map frame, as the vehicle will fly it."""
        if item.frame in LOCAL_FRAMES:
            return self.estimate.map_from_local(np.array([item.y / 1e4, item.x / 1e4, -item.z]))
        if not item.is_global:
            return None
        return self._global_target(
            item.lat_deg, item.lon_deg, item.z, item.frame, positioned=item.has_position
        )

    def _global_target(
        self, lat: float, lon: float, alt: float, frame: int, positioned: bool = True
    ) -> np.ndarray | None:
        here = self.kin.position_m
        if positioned:
            p = self.estimate.map_from_global(lat, lon, self.estimate.home_amsl_m)
            if p is None:
                return None
        else:
            p = here.copy()
        p = np.array(p, float)
        if frame in GLOBAL_RELATIVE:
            p[2] = self.estimate.home_m[2] + alt
        elif frame in GLOBAL_TERRAIN:
            p[2] = self.world.terrain_m(p[0], p[1]) + alt
        else:
            p[2] = alt - self.estimate.map_frame.origin_alt_m
        return p

    def _do_item(self, seq: int, item: MissionItem) -> None:
        # params 5 and 6 are a position only in a global frame; otherwise the plain numbers
        x, y = (item.lat_deg, item.lon_deg) if item.is_global else (float(item.x), float(item.y))
        self._do_command(item.command, [*item.params(), x, y, item.z], item.frame)

    # --- commands --------------------------------------------------------------------------
    def _on_command_long(self, msg) -> None:
        params = [msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7]
        self._command(msg, msg.command, params, M.MAV_FRAME_GLOBAL_RELATIVE_ALT)

    def _on_command_int(self, msg) -> None:
        params = [msg.param1, msg.param2, msg.param3, msg.param4, msg.x / 1e7, msg.y / 1e7, msg.z]
        self._command(msg, msg.command, params, msg.frame)

    def _command(self, msg, command: int, params: list[float], frame: int) -> None:
        component = msg.target_component
        # a retry (confirmation > 0) may be of a command already carried out whose ACK was
        # lost, or of one whose first copy was lost: the vehicle cannot tell, so, as the
        # autopilots do, it carries it out again; the two that are not idempotent (a scan,
        # a take-off) recognise their own retry below
        self._retry = getattr(msg, "confirmation", 0) > 0
        if component in (CAMERA_COMPONENT, LIDAR_COMPONENT):
            result, text = self._payload_command(component, command, params)
        elif (
            component in (0, 1)
            and self.autopilot == Autopilot.ARDUPILOT
            and any(math.isnan(v) for v in params)
        ):
            # ArduCopter 4.0.7 SITL dies on a NAV_TAKEOFF with NaN params; the simulator
            # refuses instead of dying, so a GCS that sends NaN to ArduPilot fails a fast test
            result, text = M.MAV_RESULT_DENIED, "NaN command parameter (ArduPilot 4.0 crashes on it)"
        elif component in (0, 1):
            result, text = self._do_command(command, params, frame)
        else:
            return  # not ours: another component of this system would answer
        self._retry = False  # mission items run through the same handlers, never as retries
        if text:
            self.say(M.MAV_SEVERITY_WARNING if result != M.MAV_RESULT_ACCEPTED else M.MAV_SEVERITY_INFO, text)
        ack = self.conn.mav.command_ack_encode(
            command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
        )
        self.send(ack, component if component in self.encoders else 1)

    def _payload_command(self, component: int, command: int, params: list[float]) -> tuple[int, str]:
        if command == M.MAV_CMD_REQUEST_MESSAGE:
            ok = self.streams.payload_message(component, int(params[0]), int(params[1]))
            return (M.MAV_RESULT_ACCEPTED, "") if ok else (M.MAV_RESULT_DENIED, "")
        if command != M.MAV_CMD_IMAGE_START_CAPTURE:
            return M.MAV_RESULT_UNSUPPORTED, ""
        if component == LIDAR_COMPONENT:
            return self._start_scan()
        self.photos.start(params[1], int(params[2]), self.sim_time_s)
        self._photo_captured()
        return M.MAV_RESULT_ACCEPTED, ""

    def _start_scan(self) -> tuple[int, str]:
        if self.world.city is None:
            return M.MAV_RESULT_FAILED, "LiDAR: no map loaded to scan"
        if self.lidar.busy and self._retry:
            return M.MAV_RESULT_ACCEPTED, ""  # the scan running is this command's
        index = self.lidar.trigger(self.kin.position_m, self.kin.heading_deg, self.config.speedup)
        if index is None:
            return M.MAV_RESULT_TEMPORARILY_REJECTED, "LiDAR: a scan is running"
        return M.MAV_RESULT_ACCEPTED, ""

    def _do_command(self, command: int, p: list[float], frame: int) -> tuple[int, str]:
        k = self.kin
        if command == M.MAV_CMD_COMPONENT_ARM_DISARM:
            if p[0] >= 0.5:
                return self._arm()
            if not k.on_ground and int(p[1]) != FORCE_MAGIC:
                return M.MAV_RESULT_FAILED, "Disarm: vehicle is flying"
            self._disarm("commanded")
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_DO_SET_MODE:
            mode = fm.mode_for_command(self.autopilot, self.mav_type, int(p[1]), int(p[2]))
            if mode is None or not int(p[0]) & M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
                return M.MAV_RESULT_DENIED, "Mode change: unknown mode"
            return self._set_mode(mode.name, "commanded")
        if command == M.MAV_CMD_NAV_TAKEOFF:
            return self._takeoff(p[6])
        if command == M.MAV_CMD_MISSION_START:
            if not self.armed:
                return M.MAV_RESULT_FAILED, "Mission start: not armed"
            result = self._set_mode(
                fm.standard_mode_name(self.autopilot, self.mav_type, fm.AUTO), "mission start"
            )
            if result[0] == M.MAV_RESULT_ACCEPTED:
                self._new_runner(int(p[0]) if p[0] > 0 else None)
            return result
        if command == M.MAV_CMD_NAV_LAND:
            if self.model.is_plane:
                return M.MAV_RESULT_UNSUPPORTED, "Land: a plane lands from its mission"
            self.land_target = None
            if math.isfinite(p[4]) and math.isfinite(p[5]) and (p[4] or p[5]):
                self.land_target = self._global_target(p[4], p[5], 0.0, frame)
            return self._set_mode("LAND", "land at" if self.land_target is not None else "commanded")
        if command == M.MAV_CMD_NAV_LAND_LOCAL:
            if self.model.is_plane:
                return M.MAV_RESULT_UNSUPPORTED, "Land: a plane lands from its mission"
            if self.autopilot == Autopilot.ARDUPILOT:
                return M.MAV_RESULT_UNSUPPORTED, ""  # as ArduCopter 4.0.7 SITL answers
            self.land_target = self.estimate.map_from_local(np.array([p[4], p[5], 0.0]))
            return self._set_mode("LAND", "land at")
        if command == M.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            return self._set_mode(fm.standard_mode_name(self.autopilot, self.mav_type, fm.RTL), "commanded")
        if command == M.MAV_CMD_DO_REPOSITION:
            if not self.armed or k.on_ground:
                return M.MAV_RESULT_FAILED, "Reposition: not flying"
            target = self._global_target(p[4], p[5], p[6], frame)
            if target is None:
                return M.MAV_RESULT_FAILED, "Reposition: no position estimate origin"
            if self.autopilot == Autopilot.PX4:  # PX4 holds (LOITER) at the new point
                self._set_mode("LOITER", "reposition")
                self.hold_point = target
                return M.MAV_RESULT_ACCEPTED, ""
            self._set_mode("GUIDED", "reposition")
            self.guided_target = target
            self.guided_speed = p[0] if p[0] > 0 else None
            self.guided_yaw_deg = None
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_DO_PAUSE_CONTINUE:
            if int(p[0]) == 0:
                return self._set_mode(fm.standard_mode_name(self.autopilot, self.mav_type, fm.HOLD), "pause")
            return self._set_mode(fm.standard_mode_name(self.autopilot, self.mav_type, fm.AUTO), "continue")
        if command in (M.MAV_CMD_DO_SET_ROI_LOCATION, M.MAV_CMD_DO_SET_ROI):
            target = self._global_target(p[4], p[5], p[6], frame)
            if target is None:
                return M.MAV_RESULT_FAILED, "ROI: no position estimate origin"
            self.gimbal.roi_map_m = target
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_DO_SET_ROI_NONE:
            self.gimbal.roi_map_m = None
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW:
            self.gimbal.command(p[0], p[1])
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_DO_MOUNT_CONTROL:  # pitch, roll, yaw in params 1-3
            self.gimbal.command(p[0], p[2])
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_DO_DIGICAM_CONTROL:  # camera protocol v1: param 5 shoots
            if p[4] >= 1:
                self.photos.start(0.0, 1, self.sim_time_s)
                self._photo_captured()
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_DO_CHANGE_SPEED:
            self.speed_override = p[1] if p[1] > 0 else None
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_IMAGE_START_CAPTURE:  # from a mission: p1 names the camera
            if int(p[0]) == LIDAR_COMPONENT:
                return self._start_scan()
            self.photos.start(p[1], int(p[2]), self.sim_time_s)
            self._photo_captured()
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_DO_SET_CAM_TRIGG_DIST:
            if self.photos.by_distance(p[0], k.distance_m, bool(p[2])):
                self._photo_captured()
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_REQUEST_MESSAGE:
            return (
                (M.MAV_RESULT_ACCEPTED, "")
                if self.streams.send_by_id(int(p[0]))
                else (M.MAV_RESULT_DENIED, "")
            )
        if command == M.MAV_CMD_SET_MESSAGE_INTERVAL:
            ok = self.streams.set_interval(int(p[0]), p[1])
            return (M.MAV_RESULT_ACCEPTED, "") if ok else (M.MAV_RESULT_DENIED, "")
        if command == M.MAV_CMD_GET_HOME_POSITION:
            self.streams.send_by_id(M.MAVLINK_MSG_ID_HOME_POSITION)
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES:
            with self._send_lock:
                send_autopilot_version(self.conn.mav, self.config.firmware_version)
            return M.MAV_RESULT_ACCEPTED, ""
        return M.MAV_RESULT_UNSUPPORTED, ""

    def _takeoff(self, altitude_m: float) -> tuple[int, str]:
        if not self.armed:
            return M.MAV_RESULT_FAILED, "Takeoff: not armed"
        if not math.isfinite(altitude_m) or altitude_m <= 0:
            return M.MAV_RESULT_DENIED, "Takeoff: altitude must be positive"
        if self.autopilot == Autopilot.ARDUPILOT and not self.model.is_plane:
            if self.mode.behaviour != fm.GUIDED:
                return M.MAV_RESULT_FAILED, "Takeoff: switch to GUIDED first"
            if not self.kin.on_ground:
                retry = self._retry and self.takeoff_alt_m == self.estimate.home_m[2] + altitude_m
                return (
                    (M.MAV_RESULT_ACCEPTED, "") if retry else (M.MAV_RESULT_FAILED, "Takeoff: already flying")
                )
            self.takeoff_alt_m = self.estimate.home_m[2] + altitude_m
            return M.MAV_RESULT_ACCEPTED, ""
        self.takeoff_alt_m = self.estimate.home_m[2] + altitude_m
        return self._set_mode(fm.standard_mode_name(self.autopilot, self.mav_type, fm.TAKEOFF), "takeoff")

    def _on_set_mode(self, msg) -> None:
        mode = fm.mode_of(self.autopilot, self.mav_type, msg.custom_mode)
        if mode is not None:
            self._set_mode(mode.name, "commanded")

    def _on_target_local(self, msg) -> None:
        if self.mode.behaviour != fm.GUIDED or not self.armed:
            return  # ArduPilot and PX4 ignore setpoints outside guided / offboard
        if msg.type_mask & 0b111:
            self.say(M.MAV_SEVERITY_WARNING, "Guided: only position targets are simulated")
            return
        ned = np.array([msg.x, msg.y, msg.z], float)
        if msg.coordinate_frame == M.MAV_FRAME_LOCAL_NED:
            local = np.array([ned[1], ned[0], -ned[2]])
        elif msg.coordinate_frame == M.MAV_FRAME_LOCAL_OFFSET_NED:
            local = self.estimate.local_from_map(self.kin.position_m) + np.array([ned[1], ned[0], -ned[2]])
        elif msg.coordinate_frame == M.MAV_FRAME_BODY_OFFSET_NED:
            h = math.radians(self.estimate.local_heading_deg(self.kin.heading_deg))
            east = ned[0] * math.sin(h) + ned[1] * math.cos(h)
            north = ned[0] * math.cos(h) - ned[1] * math.sin(h)
            local = self.estimate.local_from_map(self.kin.position_m) + np.array([east, north, -ned[2]])
        else:
            self.say(M.MAV_SEVERITY_WARNING, f"Guided: frame {msg.coordinate_frame} not supported")
            return
        self.guided_target = self.estimate.map_from_local(local)
        self.guided_speed = None
        # bit 10 clear: the target's yaw (radians from the local frame's north) is to be flown
        use_yaw = not msg.type_mask & 0x400 and math.isfinite(msg.yaw)
        self.guided_yaw_deg = self.estimate.map_heading_deg(math.degrees(msg.yaw)) if use_yaw else None

    def _on_target_global(self, msg) -> None:
        if self.mode.behaviour != fm.GUIDED or not self.armed or msg.type_mask & 0b111:
            return
        target = self._global_target(msg.lat_int / 1e7, msg.lon_int / 1e7, msg.alt, msg.coordinate_frame)
        if target is not None:
            self.guided_target = target

    def _on_origin(self, msg) -> None:
        self.estimate.set_origin(msg.latitude / 1e7, msg.longitude / 1e7, msg.altitude / 1000)
        self.say(M.MAV_SEVERITY_INFO, "EKF origin set")
        self.streams.send_by_id(M.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN)

    def _on_timesync(self, msg) -> None:
        if msg.tc1 == 0:
            self.send(self.conn.mav.timesync_encode(time.monotonic_ns(), msg.ts1))

    # --- payload reports -------------------------------------------------------------------
    def _photo_captured(self) -> None:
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
    def _home_global(self) -> tuple[float, float, float] | None:
        return self.estimate.global_from_map(self.estimate.home_m)

    @property
    def true_position_m(self) -> np.ndarray:
        return self.kin.position_m.copy()


def _default_frame():
    from gcs.defaults import DEFAULT_POI_LAT_LON_ALT
    from planning.geo import LocalFrame

    lat, lon, _ = DEFAULT_POI_LAT_LON_ALT
    return LocalFrame(lat, lon)
