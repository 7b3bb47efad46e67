"""The telemetry a simulated vehicle streams, at the rates ArduPilot's defaults give a GCS.

Rates are in wall time (what a link carries), whatever the speed-up. A GCS may change a
rate with SET_MESSAGE_INTERVAL or ask for one message with REQUEST_MESSAGE. Positions
are what the vehicle believes: LOCAL_POSITION_NED in its own frame, and, GPS-denied,
GLOBAL_POSITION_INT only once it has an origin (then carrying its drift).
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

from gcs import flight_modes as fm
from gcs.conventions import Autopilot
from gcs.mavlink import mavlink
from gcs.sim.captures import Captures
from gcs.sim.components import CAMERA_COMPONENT, LIDAR_COMPONENT
from gcs.sim.payload import euler_quaternion
from planning.geo import wrap_deg

if TYPE_CHECKING:
    from gcs.sim.vehicle import SimVehicle

M = mavlink
BATTERY_FULL_V, BATTERY_EMPTY_V = 16.8, 13.2
DEFAULT_RATES_HZ = {
    M.MAVLINK_MSG_ID_HEARTBEAT: 1.0,
    M.MAVLINK_MSG_ID_SYS_STATUS: 2.0,
    M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 10.0,
    M.MAVLINK_MSG_ID_LOCAL_POSITION_NED: 10.0,
    M.MAVLINK_MSG_ID_ATTITUDE: 10.0,
    M.MAVLINK_MSG_ID_VFR_HUD: 4.0,
    M.MAVLINK_MSG_ID_GPS_RAW_INT: 2.0,
    M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 2.0,
    M.MAVLINK_MSG_ID_MISSION_CURRENT: 2.0,
    M.MAVLINK_MSG_ID_GIMBAL_DEVICE_ATTITUDE_STATUS: 5.0,
    M.MAVLINK_MSG_ID_HOME_POSITION: 0.2,
}


class Streams:
    def __init__(self, vehicle: SimVehicle) -> None:
        self.v = vehicle
        self.rates_hz = dict(DEFAULT_RATES_HZ)
        self._next: dict[int, float] = {}
        self._last_attitude = (0.0, 0.0)  # (sim time, yaw) of the last ATTITUDE sent
        # what each capturing component announced, for a GCS that asks again
        self.captures = {c: Captures() for c in (CAMERA_COMPONENT, LIDAR_COMPONENT)}
        self._builders = {
            M.MAVLINK_MSG_ID_HEARTBEAT: self._heartbeats,
            M.MAVLINK_MSG_ID_SYS_STATUS: self._sys_status,
            M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: self._global_position,
            M.MAVLINK_MSG_ID_LOCAL_POSITION_NED: self._local_position,
            M.MAVLINK_MSG_ID_ATTITUDE: self._attitude,
            M.MAVLINK_MSG_ID_VFR_HUD: self._vfr_hud,
            M.MAVLINK_MSG_ID_GPS_RAW_INT: self._gps_raw,
            M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: self._extended_sys_state,
            M.MAVLINK_MSG_ID_MISSION_CURRENT: self._mission_current,
            M.MAVLINK_MSG_ID_GIMBAL_DEVICE_ATTITUDE_STATUS: self._gimbal,
            M.MAVLINK_MSG_ID_HOME_POSITION: self._home,
            M.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN: self._origin,
            M.MAVLINK_MSG_ID_AUTOPILOT_VERSION: self._version,
        }

    @property
    def boot_ms(self) -> int:
        """The vehicle's own clock, as an autopilot's time_boot_ms is: simulated time, which
        runs ``speedup`` times faster than the wall's (a GCS that waits in vehicle time
        waits as long for the simulator as for the real thing)."""
        return int(self.v.sim_time_s * 1000) & 0xFFFFFFFF

    def tick(self, now: float) -> None:
        for msg_id, hz in self.rates_hz.items():
            if hz <= 0:
                continue
            due = self._next.get(msg_id, 0.0)
            if now >= due:
                self._builders[msg_id]()
                self._next[msg_id] = max(due + 1.0 / hz, now - 0.5 / hz)

    def send_by_id(self, msg_id: int) -> bool:
        builder = self._builders.get(msg_id)
        if builder is None:
            return False
        builder()
        return True

    def set_interval(self, msg_id: int, interval_us: float) -> bool:
        if msg_id not in self._builders:
            return False
        if interval_us == 0:
            self.rates_hz[msg_id] = DEFAULT_RATES_HZ.get(msg_id, 0.0)
        else:
            self.rates_hz[msg_id] = 0.0 if interval_us < 0 else 1e6 / interval_us
        self._next.pop(msg_id, None)
        return True

    def home_changed(self) -> None:
        self._next.pop(M.MAVLINK_MSG_ID_HOME_POSITION, None)

    # --- builders --------------------------------------------------------------------------
    def _heartbeats(self) -> None:
        v = self.v
        base = v.mode.base_mode | (M.MAV_MODE_FLAG_SAFETY_ARMED if v.armed else 0)
        if v.kin.crashed:
            state = M.MAV_STATE_EMERGENCY
        elif v.armed:
            state = M.MAV_STATE_ACTIVE
        else:
            state = M.MAV_STATE_STANDBY
        autopilot = Autopilot(v.autopilot).heartbeat_id
        v.send(v.conn.mav.heartbeat_encode(v.mav_type, autopilot, base, v.mode.custom_mode, state))
        for component in v.encoders:
            hb = v.encoders[component].heartbeat_encode(
                M.MAV_TYPE_CAMERA, M.MAV_AUTOPILOT_INVALID, 0, 0, M.MAV_STATE_ACTIVE
            )
            v.send(hb, component)

    def _sys_status(self) -> None:
        v = self.v
        left = max(0.0, 1.0 - v.battery_used)
        volts = BATTERY_EMPTY_V + (BATTERY_FULL_V - BATTERY_EMPTY_V) * left
        sensors = M.MAV_SYS_STATUS_SENSOR_3D_GYRO | M.MAV_SYS_STATUS_SENSOR_3D_ACCEL
        if not v.estimate.gps_denied:
            sensors |= M.MAV_SYS_STATUS_SENSOR_GPS
        v.send(
            v.conn.mav.sys_status_encode(
                sensors,
                sensors,
                sensors,
                300,
                int(volts * 1000),
                1500 if v.armed else 50,
                int(left * 100),
                0,
                0,
                0,
                0,
                0,
                0,
            )
        )

    def _global_position(self) -> None:
        v = self.v
        g = v.estimate.global_from_map(v.kin.position_m)
        if g is None:
            return  # GPS-denied and no origin: no global position to give
        lat, lon, alt = g
        vel = v.estimate.local_vector(v.kin.velocity_m_s)
        heading = v.estimate.local_heading_deg(v.kin.heading_deg)
        rel = v.kin.position_m[2] - v.estimate.home_m[2]
        v.send(
            v.conn.mav.global_position_int_encode(
                self.boot_ms,
                round(lat * 1e7),
                round(lon * 1e7),
                round(alt * 1000),
                round(rel * 1000),
                round(vel[1] * 100),
                round(vel[0] * 100),
                round(-vel[2] * 100),
                round(heading * 100) % 36000,
            )
        )

    def _local_position(self) -> None:
        v = self.v
        p = v.estimate.local_from_map(v.kin.position_m)
        vel = v.estimate.local_vector(v.kin.velocity_m_s)
        v.send(v.conn.mav.local_position_ned_encode(self.boot_ms, p[1], p[0], -p[2], vel[1], vel[0], -vel[2]))

    def attitude_deg(self) -> tuple[float, float, float]:
        """(roll, pitch, yaw in the vehicle's frame): a copter leans into its speed, a plane
        banks into its turn."""
        v = self.v
        k = v.kin
        yaw = v.estimate.local_heading_deg(k.heading_deg)
        if v.model.is_plane:
            if k.on_ground:
                return 0.0, 0.0, yaw
            roll = math.degrees(math.atan(k.ground_speed_m_s * math.radians(k.turn_rate_deg_s) / 9.81))
            pitch = math.degrees(math.atan2(k.velocity_m_s[2], max(k.ground_speed_m_s, 1.0)))
            return roll, pitch, yaw
        h = math.radians(k.heading_deg)
        forward = k.velocity_m_s[0] * math.sin(h) + k.velocity_m_s[1] * math.cos(h)
        side = k.velocity_m_s[0] * math.cos(h) - k.velocity_m_s[1] * math.sin(h)
        return math.degrees(math.atan(0.03 * side)), -math.degrees(math.atan(0.03 * forward)), yaw

    def _attitude(self) -> None:
        v = self.v
        roll, pitch, yaw = self.attitude_deg()
        yaw_rad = math.radians(yaw if yaw <= 180 else yaw - 360)
        # the turn rate since the last ATTITUDE, in the vehicle's (simulated) time
        last_t, last_yaw = self._last_attitude
        dt = v.sim_time_s - last_t
        rate = math.radians(wrap_deg(yaw - last_yaw) / dt) if dt > 1e-6 else 0.0
        self._last_attitude = (v.sim_time_s, yaw)
        v.send(
            v.conn.mav.attitude_encode(
                self.boot_ms, math.radians(roll), math.radians(pitch), yaw_rad, 0, 0, rate
            )
        )

    def _vfr_hud(self) -> None:
        v = self.v
        k = v.kin
        rel = k.position_m[2] - v.estimate.home_m[2]
        heading = round(v.estimate.local_heading_deg(k.heading_deg)) % 360
        throttle = 50 if v.armed and not k.on_ground else 0
        v.send(
            v.conn.mav.vfr_hud_encode(
                k.ground_speed_m_s, k.ground_speed_m_s, heading, throttle, rel, k.velocity_m_s[2]
            )
        )

    def _gps_raw(self) -> None:
        v = self.v
        if v.estimate.gps_denied:
            v.send(
                v.conn.mav.gps_raw_int_encode(
                    0, M.GPS_FIX_TYPE_NO_FIX, 0, 0, 0, 65535, 65535, 65535, 65535, 0
                )
            )
            return
        lat, lon, alt = v.estimate.global_from_map(v.kin.position_m)
        v.send(
            v.conn.mav.gps_raw_int_encode(
                0,
                M.GPS_FIX_TYPE_3D_FIX,
                round(lat * 1e7),
                round(lon * 1e7),
                round(alt * 1000),
                80,
                120,
                round(v.kin.ground_speed_m_s * 100),
                65535,
                14,
            )
        )

    def _extended_sys_state(self) -> None:
        v = self.v
        k = v.kin
        if k.on_ground:
            landed = M.MAV_LANDED_STATE_ON_GROUND
        elif v.modes.landing:
            landed = M.MAV_LANDED_STATE_LANDING
        elif k.velocity_m_s[2] > 0.3 and k.position_m[2] - v.estimate.home_m[2] < 5:
            landed = M.MAV_LANDED_STATE_TAKEOFF
        else:
            landed = M.MAV_LANDED_STATE_IN_AIR
        vtol = M.MAV_VTOL_STATE_FW if v.model.is_plane else M.MAV_VTOL_STATE_MC
        v.send(v.conn.mav.extended_sys_state_encode(vtol, landed))

    def _mission_current(self) -> None:
        v = self.v
        items = v.missions.missions[0]
        seq = (
            v.modes.runner.current_seq
            if v.modes.runner is not None
            else (1 if v.autopilot == Autopilot.ARDUPILOT and items else 0)
        )
        if v.modes.runner is None:
            state = M.MISSION_STATE_NO_MISSION if not items else M.MISSION_STATE_NOT_STARTED
        elif v.modes.runner.finished:
            state = M.MISSION_STATE_COMPLETE
        elif v.mode.behaviour == fm.AUTO:
            state = M.MISSION_STATE_ACTIVE
        else:
            state = M.MISSION_STATE_PAUSED
        v.send(v.conn.mav.mission_current_encode(seq, len(items), state, int(v.mode.behaviour == fm.AUTO)))

    def _gimbal(self) -> None:
        v = self.v
        g = v.gimbal
        yaw_local = v.estimate.local_heading_deg(g.earth_yaw_deg(v.kin.heading_deg))
        q = euler_quaternion(0.0, g.pitch_deg, yaw_local)
        flags = M.GIMBAL_DEVICE_FLAGS_YAW_IN_EARTH_FRAME
        nan = float("nan")
        v.send(
            v.conn.mav.gimbal_device_attitude_status_encode(
                0, 0, self.boot_ms, flags, q, nan, nan, nan, 0, nan, nan, 1
            )
        )

    def _home(self) -> None:
        v = self.v
        g = v.estimate.global_from_map(v.estimate.home_m)
        local = v.estimate.local_from_map(v.estimate.home_m)
        lat, lon, alt = g if g is not None else (0.0, 0.0, 0.0)
        if g is None and v.estimate.gps_denied:
            return
        v.send(
            v.conn.mav.home_position_encode(
                round(lat * 1e7),
                round(lon * 1e7),
                round(alt * 1000),
                local[1],
                local[0],
                -local[2],
                (1, 0, 0, 0),
                0,
                0,
                0,
            )
        )

    def _origin(self) -> None:
        v = self.v
        o = v.estimate.origin
        if o is None:
            return
        v.send(
            v.conn.mav.gps_global_origin_encode(
                round(o.origin_lat_deg * 1e7), round(o.origin_lon_deg * 1e7), round(o.origin_alt_m * 1000)
            )
        )

    def _version(self) -> None:
        v = self.v
        caps = (
            M.MAV_PROTOCOL_CAPABILITY_MISSION_INT
            | M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
            | M.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
            | M.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
            | M.MAV_PROTOCOL_CAPABILITY_FTP
            | M.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
            | M.MAV_PROTOCOL_CAPABILITY_MAVLINK2
        )
        v.send(
            v.conn.mav.autopilot_version_encode(caps, 0, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, v.sysid)
        )

    def payload_message(self, component: int, msg_id: int, index: int) -> bool:
        """REQUEST_MESSAGE to the camera or the LiDAR: its capture status, or an image's
        CAMERA_IMAGE_CAPTURED again (the way a GCS recovers one lost on the link)."""
        v = self.v
        count = v.lidar.count if component == LIDAR_COMPONENT else v.photos.taken
        msg = self.captures[component].answer_request(
            v.encoders[component], self.boot_ms, count, msg_id, index
        )
        if msg is not None:
            v.send(msg, component)
        return msg is not None

    def item_reached(self, seq: int) -> None:
        """MISSION_ITEM_REACHED, and the vehicle's log of it (for tests)."""
        self.v.reached_log.append(seq)
        self.v.send(self.v.conn.mav.mission_item_reached_encode(seq))

    def on_timesync(self, msg) -> None:
        """Answer a GCS's TIMESYNC request (tc1 = 0) with the vehicle's clock in ns."""
        if msg.tc1 == 0:
            self.v.send(self.v.conn.mav.timesync_encode(time.monotonic_ns(), msg.ts1))

    def image_captured(self, component: int, index: int, url: str, ok: bool) -> None:
        v = self.v
        g = v.estimate.global_from_map(v.kin.position_m)
        rel = v.kin.position_m[2] - v.estimate.home_m[2]
        msg = self.captures[component].captured(
            v.encoders[component],
            self.boot_ms,
            index,
            url,
            ok,
            g if g is not None else (0.0, 0.0, 0.0),
            rel,
            self.attitude_deg(),
        )
        v.send(msg, component)
