"""The vehicle as the GCS last heard it: a typed state kept up to date from its messages,
and the health of the link it came over.

``Telemetry`` subscribes to one vehicle's messages on a ``Link`` and folds them into a
``VehicleState`` (position, attitude, battery, mode, armed, landed state, mission
progress, gimbal, status texts). Link health is measured, not assumed: the age of the
last HEARTBEAT, packet loss from the gaps in the MAVLink sequence numbers of that
vehicle's messages (per component, wrapping at 256), and the round trip of the last
TIMESYNC exchange. ``snapshot()`` returns a consistent copy for the UI.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from dataclasses import dataclass, field, replace

from gcs.conventions import Autopilot
from gcs.flight_modes import mode_of
from gcs.link import Link
from gcs.mavlink import enum_name, mavlink
from gcs.mode_name import ModeName
from missions.behaviour import Behaviour
from missions.landed_state import LandedState


@dataclass(frozen=True)
class LinkHealth:
    heartbeat_age_s: float = math.inf
    packet_age_s: float = math.inf  # since any message from the vehicle (its streams run at 4 Hz+)
    packets_received: int = 0
    packets_lost: int = 0
    rtt_s: float = math.nan

    @property
    def loss_fraction(self) -> float:
        n = self.packets_received + self.packets_lost
        return self.packets_lost / n if n else 0.0


@dataclass(frozen=True)
class VehicleState:
    system_id: int
    lat_deg: float = math.nan
    lon_deg: float = math.nan
    alt_amsl_m: float = math.nan
    alt_rel_m: float = math.nan
    local_ned_m: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    velocity_ned_m_s: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    roll_deg: float = math.nan
    pitch_deg: float = math.nan
    yaw_deg: float = math.nan
    yaw_rate_deg_s: float = math.nan  # ATTITUDE.yawspeed: a turn still under way shows here
    boot_ms: int = -1  # the vehicle's own clock (ATTITUDE.time_boot_ms); SITL's runs at its speed-up
    heading_deg: float = math.nan
    battery_v: float = math.nan
    battery_pct: float = math.nan
    armed: bool = False
    # the firmware's name for its mode (UNKNOWN, falsy, until a HEARTBEAT names one)
    mode: ModeName = ModeName.UNKNOWN
    # what the mode does, whatever the firmware calls it
    behaviour: Behaviour = Behaviour.UNKNOWN
    custom_mode: int = 0  # HEARTBEAT.custom_mode, the number behind ``mode``
    autopilot: Autopilot | None = None  # None until the first HEARTBEAT
    mav_type: str = ""  # MAV_TYPE's name, e.g. MAV_TYPE_QUADROTOR
    landed_state: LandedState = LandedState.UNDEFINED
    mission_current: int = -1
    mission_reached: tuple[int, ...] = ()
    gimbal_quaternion: tuple[float, float, float, float] | None = None
    status_texts: tuple[str, ...] = ()
    link: LinkHealth = field(default_factory=LinkHealth)
    # the flight picture QGroundControl's fly view gives
    gps_fix: str = ""  # GPS_FIX_TYPE without its prefix: NO_FIX, 3D_FIX, RTK_FIXED ...
    satellites: int = -1
    hdop: float = math.nan
    ekf_flags: int = -1  # EKF_STATUS_REPORT.flags (ESTIMATOR_STATUS_FLAGS bits)
    groundspeed_m_s: float = math.nan
    climb_m_s: float = math.nan
    home_lat_lon_deg: tuple[float, float] | None = None
    # NAV_CONTROLLER_OUTPUT: how far the waypoint or guided target is (0: none)
    target_distance_m: float = math.nan
    target_alt_error_m: float = math.nan

    @property
    def mode_label(self) -> str:
        """The mode for a person: its name, ``mode N`` for a number no table holds, ``-``
        before the first HEARTBEAT."""
        if self.mode:
            return str(self.mode)
        return f"mode {self.custom_mode}" if self.autopilot is not None else "-"


class Telemetry:
    def __init__(self, link: Link, system_id: int = 1, texts_kept: int = 50) -> None:
        self.link, self.sysid = link, system_id
        self._state = VehicleState(system_id)
        self._lock = threading.Lock()
        self._last_seq: dict[int, int] = {}
        self._received = self._lost = 0
        self._last_heartbeat = -math.inf
        self._last_packet = -math.inf
        self._texts: deque[str] = deque(maxlen=texts_kept)
        self._reached: deque[int] = deque(maxlen=200)
        self._sub = link.subscribe(None)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"telemetry {system_id}", daemon=True)
        self._thread.start()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self.link.unsubscribe(self._sub)

    def __enter__(self) -> Telemetry:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def snapshot(self) -> VehicleState:
        with self._lock:
            # the link notes every vehicle heartbeat, also the ones before we subscribed
            last = max(self._last_heartbeat, self.link.last_heartbeat_s.get(self.sysid, -math.inf))
            now = time.monotonic()
            age = now - last if math.isfinite(last) else math.inf
            packet_age = (
                now - max(self._last_packet, last)
                if math.isfinite(max(self._last_packet, last))
                else math.inf
            )
            health = replace(
                self._state.link,
                heartbeat_age_s=age,
                packet_age_s=packet_age,
                packets_received=self._received,
                packets_lost=self._lost,
            )
            return replace(
                self._state,
                link=health,
                status_texts=tuple(self._texts),
                mission_reached=tuple(self._reached),
            )

    def _run(self) -> None:
        while not self._stop.is_set():
            msg = self._sub.get(0.1)
            if msg is None or msg.get_srcSystem() != self.sysid:
                continue
            with self._lock:
                self._count(msg)
                self._fold(msg)

    def _count(self, msg) -> None:
        self._last_packet = time.monotonic()
        comp, seq = msg.get_srcComponent(), msg.get_seq()
        last = self._last_seq.get(comp)
        if last is not None:
            gap = (seq - last - 1) % 256
            if gap < 128:  # a large jump backwards is a reboot or a duplicate, not loss
                self._lost += gap
        self._last_seq[comp] = seq
        self._received += 1

    def _fold(self, msg) -> None:
        s, kind = self._state, msg.get_type()
        if kind == "HEARTBEAT" and msg.autopilot == mavlink.MAV_AUTOPILOT_INVALID:
            pass  # a camera, gimbal or GCS on the same system: not the autopilot's state
        elif kind == "HEARTBEAT" and msg.type != mavlink.MAV_TYPE_GCS:
            self._last_heartbeat = time.monotonic()
            autopilot = Autopilot.from_heartbeat(msg.autopilot)
            mode = mode_of(autopilot, msg.type, msg.custom_mode)
            s = replace(
                s,
                armed=bool(msg.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED),
                custom_mode=msg.custom_mode,
                mode=ModeName.of(mode.name) if mode is not None else ModeName.UNKNOWN,
                behaviour=mode.behaviour if mode is not None else Behaviour.UNKNOWN,
                autopilot=autopilot,
                mav_type=enum_name("MAV_TYPE", msg.type),
            )
        elif kind == "GLOBAL_POSITION_INT":
            s = replace(
                s,
                lat_deg=msg.lat / 1e7,
                lon_deg=msg.lon / 1e7,
                alt_amsl_m=msg.alt / 1000,
                alt_rel_m=msg.relative_alt / 1000,
                heading_deg=msg.hdg / 100 if msg.hdg != 65535 else math.nan,
            )
        elif kind == "LOCAL_POSITION_NED":
            s = replace(s, local_ned_m=(msg.x, msg.y, msg.z), velocity_ned_m_s=(msg.vx, msg.vy, msg.vz))
        elif kind == "ATTITUDE":
            s = replace(
                s,
                roll_deg=math.degrees(msg.roll),
                pitch_deg=math.degrees(msg.pitch),
                yaw_deg=math.degrees(msg.yaw) % 360,
                yaw_rate_deg_s=math.degrees(msg.yawspeed),
                boot_ms=int(msg.time_boot_ms),
            )
        elif kind == "SYS_STATUS":
            volts = msg.voltage_battery / 1000 if msg.voltage_battery != 65535 else math.nan
            pct = float(msg.battery_remaining) if msg.battery_remaining >= 0 else math.nan
            s = replace(s, battery_v=volts, battery_pct=pct)
        elif kind == "EXTENDED_SYS_STATE":
            s = replace(s, landed_state=LandedState.from_wire(msg.landed_state))
        elif kind == "MISSION_CURRENT":
            s = replace(s, mission_current=msg.seq)
        elif kind == "MISSION_ITEM_REACHED":
            self._reached.append(msg.seq)
        elif kind == "STATUSTEXT":
            self._texts.append(
                f"{enum_name('MAV_SEVERITY', msg.severity).replace('MAV_SEVERITY_', '')}: {msg.text}"
            )
        elif kind == "GPS_RAW_INT":
            s = replace(
                s,
                gps_fix=enum_name("GPS_FIX_TYPE", msg.fix_type).replace("GPS_FIX_TYPE_", ""),
                satellites=msg.satellites_visible if msg.satellites_visible != 255 else -1,
                hdop=msg.eph / 100 if msg.eph != 65535 else math.nan,
            )
        elif kind == "EKF_STATUS_REPORT":
            s = replace(s, ekf_flags=int(msg.flags))
        elif kind == "VFR_HUD":
            s = replace(s, groundspeed_m_s=float(msg.groundspeed), climb_m_s=float(msg.climb))
        elif kind == "NAV_CONTROLLER_OUTPUT":
            s = replace(s, target_distance_m=float(msg.wp_dist), target_alt_error_m=float(msg.alt_error))
        elif kind == "HOME_POSITION":
            s = replace(s, home_lat_lon_deg=(msg.latitude / 1e7, msg.longitude / 1e7))
        elif kind == "GIMBAL_DEVICE_ATTITUDE_STATUS":
            s = replace(s, gimbal_quaternion=tuple(float(v) for v in msg.q))
        elif kind == "TIMESYNC" and msg.tc1 != 0:
            rtt = (time.monotonic_ns() - msg.ts1) / 1e9
            if 0 < rtt < 10:
                s = replace(s, link=replace(s.link, rtt_s=rtt))
        self._state = s

    def ping(self) -> None:
        """Start a TIMESYNC exchange; the vehicle's reply sets ``link.rtt_s``."""
        self.link.send(self.link.mav.timesync_encode(0, time.monotonic_ns()))
