"""The telemetry a simulated vehicle streams, at the rates ArduPilot's defaults give a GCS.

Rates are in wall time (what a link carries), whatever the speed-up. A GCS may change a
rate with SET_MESSAGE_INTERVAL or ask for one message with REQUEST_MESSAGE. Positions
are what the vehicle believes: LOCAL_POSITION_NED in its own frame, and, GPS-denied,
GLOBAL_POSITION_INT only once it has an origin (then carrying its drift).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

from gcs.mavlink import mavlink
from gcs.sim.captures import Captures
from gcs.sim.components import CAMERA_COMPONENT, LIDAR_COMPONENT
from gcs.sim.estimate import Estimate
from gcs.sim.payload import euler_quaternion
from gcs.sim.snapshot import VehicleSnapshot
from missions.autopilot import Autopilot
from planning.geo import wrap_deg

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
    M.MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT: 2.0,
    M.MAVLINK_MSG_ID_EKF_STATUS_REPORT: 1.0,
}
# what the EKF estimates with GPS, and without it (odometry only: relative position)
EKF_ALWAYS = (
    M.ESTIMATOR_ATTITUDE | M.ESTIMATOR_VELOCITY_HORIZ | M.ESTIMATOR_VELOCITY_VERT
    | M.ESTIMATOR_POS_HORIZ_REL | M.ESTIMATOR_POS_VERT_ABS | M.ESTIMATOR_PRED_POS_HORIZ_REL
)  # fmt: skip
EKF_WITH_GPS = M.ESTIMATOR_POS_HORIZ_ABS | M.ESTIMATOR_PRED_POS_HORIZ_ABS


class Streams:
    """``snapshot`` gives the vehicle's state for each message (``VehicleSnapshot``);
    ``send(msg, component)`` puts a message on the link; ``mav`` encodes as the autopilot,
    ``encoders`` as each payload component. The estimate is read, never changed."""

    def __init__(
        self,
        snapshot: Callable[[], VehicleSnapshot],
        send: Callable[..., None],
        mav,
        encoders: dict,
        estimate: Estimate,
        identity: tuple[int, Autopilot, int, bool],
        reached_log: list[int],
    ) -> None:
        self.snapshot, self.send, self.mav, self.encoders, self.estimate = (
            snapshot,
            send,
            mav,
            encoders,
            estimate,
        )
        self.sysid, self.autopilot, self.mav_type, self.is_plane = identity
        self.reached_log = reached_log  # MISSION_ITEM_REACHED sent, in order (for tests)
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
            M.MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT: self._nav_controller,
            M.MAVLINK_MSG_ID_EKF_STATUS_REPORT: self._ekf_status,
        }

    def tick(self, now: float) -> None:
        s = None  # one snapshot for every message due this tick
        for msg_id, hz in self.rates_hz.items():
            if hz <= 0:
                continue
            due = self._next.get(msg_id, 0.0)
            if now >= due:
                s = s or self.snapshot()
                self._builders[msg_id](s)
                self._next[msg_id] = max(due + 1.0 / hz, now - 0.5 / hz)

    def send_by_id(self, msg_id: int) -> bool:
        if msg_id not in self._builders:
            return False
        self._builders[msg_id](self.snapshot())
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
    def _heartbeats(self, s: VehicleSnapshot) -> None:
        base = s.mode.base_mode | (M.MAV_MODE_FLAG_SAFETY_ARMED if s.armed else 0)
        if s.crashed:
            state = M.MAV_STATE_EMERGENCY
        elif s.armed:
            state = M.MAV_STATE_ACTIVE
        else:
            state = M.MAV_STATE_STANDBY
        autopilot = Autopilot(self.autopilot).heartbeat_id
        self.send(self.mav.heartbeat_encode(self.mav_type, autopilot, base, s.mode.custom_mode, state))
        for component in self.encoders:
            hb = self.encoders[component].heartbeat_encode(
                M.MAV_TYPE_CAMERA, M.MAV_AUTOPILOT_INVALID, 0, 0, M.MAV_STATE_ACTIVE
            )
            self.send(hb, component)

    def _sys_status(self, s: VehicleSnapshot) -> None:
        e = self.estimate
        left = max(0.0, 1.0 - s.battery_used)
        volts = BATTERY_EMPTY_V + (BATTERY_FULL_V - BATTERY_EMPTY_V) * left
        sensors = M.MAV_SYS_STATUS_SENSOR_3D_GYRO | M.MAV_SYS_STATUS_SENSOR_3D_ACCEL
        if not e.gps_denied:
            sensors |= M.MAV_SYS_STATUS_SENSOR_GPS
        self.send(
            self.mav.sys_status_encode(
                sensors,
                sensors,
                sensors,
                300,
                int(volts * 1000),
                1500 if s.armed else 50,
                int(left * 100),
                0,
                0,
                0,
                0,
                0,
                0,
            )
        )

    def _global_position(self, s: VehicleSnapshot) -> None:
        e = self.estimate
        g = e.global_from_map(s.position_m)
        if g is None:
            return  # GPS-denied and no origin: no global position to give
        lat, lon, alt = g
        vel = e.local_vector(s.velocity_m_s)
        heading = e.local_heading_deg(s.heading_deg)
        rel = s.position_m[2] - e.home_m[2]
        self.send(
            self.mav.global_position_int_encode(
                s.boot_ms,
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

    def _local_position(self, s: VehicleSnapshot) -> None:
        e = self.estimate
        p = e.local_from_map(s.position_m)
        vel = e.local_vector(s.velocity_m_s)
        self.send(self.mav.local_position_ned_encode(s.boot_ms, p[1], p[0], -p[2], vel[1], vel[0], -vel[2]))

    def attitude_deg(self, s: VehicleSnapshot) -> tuple[float, float, float]:
        """(roll, pitch, yaw in the vehicle's frame): a copter leans into its speed, a plane
        banks into its turn."""
        e = self.estimate
        yaw = e.local_heading_deg(s.heading_deg)
        if self.is_plane:
            if s.on_ground:
                return 0.0, 0.0, yaw
            roll = math.degrees(math.atan(s.ground_speed_m_s * math.radians(s.turn_rate_deg_s) / 9.81))
            pitch = math.degrees(math.atan2(s.velocity_m_s[2], max(s.ground_speed_m_s, 1.0)))
            return roll, pitch, yaw
        h = math.radians(s.heading_deg)
        forward = s.velocity_m_s[0] * math.sin(h) + s.velocity_m_s[1] * math.cos(h)
        side = s.velocity_m_s[0] * math.cos(h) - s.velocity_m_s[1] * math.sin(h)
        return math.degrees(math.atan(0.03 * side)), -math.degrees(math.atan(0.03 * forward)), yaw

    def _attitude(self, s: VehicleSnapshot) -> None:
        roll, pitch, yaw = self.attitude_deg(s)
        yaw_rad = math.radians(yaw if yaw <= 180 else yaw - 360)
        # the turn rate since the last ATTITUDE, in the vehicle's (simulated) time
        last_t, last_yaw = self._last_attitude
        dt = s.sim_time_s - last_t
        rate = math.radians(wrap_deg(yaw - last_yaw) / dt) if dt > 1e-6 else 0.0
        self._last_attitude = (s.sim_time_s, yaw)
        self.send(
            self.mav.attitude_encode(s.boot_ms, math.radians(roll), math.radians(pitch), yaw_rad, 0, 0, rate)
        )

    def _vfr_hud(self, s: VehicleSnapshot) -> None:
        e = self.estimate
        rel = s.position_m[2] - e.home_m[2]
        heading = round(e.local_heading_deg(s.heading_deg)) % 360
        throttle = 50 if s.armed and not s.on_ground else 0
        self.send(
            self.mav.vfr_hud_encode(
                s.ground_speed_m_s, s.ground_speed_m_s, heading, throttle, rel, s.velocity_m_s[2]
            )
        )

    def _nav_controller(self, s: VehicleSnapshot) -> None:
        """The distance to where it flies, as ArduPilot reports it: horizontal metres to the
        waypoint (0 with none) and the altitude still to go."""
        dist, alt_error, bearing = 0, 0.0, 0
        if s.target_m is not None:
            east, north, up = s.target_m - s.position_m
            dist, alt_error = min(round(math.hypot(east, north)), 65535), float(up)
            bearing = round(math.degrees(math.atan2(east, north)))
        self.send(self.mav.nav_controller_output_encode(0.0, 0.0, 0, bearing, dist, alt_error, 0.0, 0.0))

    def _ekf_status(self, s: VehicleSnapshot) -> None:
        """ArduPilot's EKF_STATUS_REPORT: GPS-denied, the horizontal position is relative only."""
        flags = EKF_ALWAYS | (0 if self.estimate.gps_denied else EKF_WITH_GPS)
        self.send(self.mav.ekf_status_report_encode(flags, 0.1, 0.1, 0.1, 0.0, 0.1))

    def _gps_raw(self, s: VehicleSnapshot) -> None:
        e = self.estimate
        if e.gps_denied:
            self.send(
                self.mav.gps_raw_int_encode(0, M.GPS_FIX_TYPE_NO_FIX, 0, 0, 0, 65535, 65535, 65535, 65535, 0)
            )
            return
        lat, lon, alt = e.global_from_map(s.position_m)
        self.send(
            self.mav.gps_raw_int_encode(
                0,
                M.GPS_FIX_TYPE_3D_FIX,
                round(lat * 1e7),
                round(lon * 1e7),
                round(alt * 1000),
                80,
                120,
                round(s.ground_speed_m_s * 100),
                65535,
                14,
            )
        )

    def _extended_sys_state(self, s: VehicleSnapshot) -> None:
        e = self.estimate
        if s.on_ground:
            landed = M.MAV_LANDED_STATE_ON_GROUND
        elif s.landing:
            landed = M.MAV_LANDED_STATE_LANDING
        elif s.velocity_m_s[2] > 0.3 and s.position_m[2] - e.home_m[2] < 5:
            landed = M.MAV_LANDED_STATE_TAKEOFF
        else:
            landed = M.MAV_LANDED_STATE_IN_AIR
        vtol = M.MAV_VTOL_STATE_FW if self.is_plane else M.MAV_VTOL_STATE_MC
        self.send(self.mav.extended_sys_state_encode(vtol, landed))

    def _mission_current(self, s: VehicleSnapshot) -> None:
        self.send(
            self.mav.mission_current_encode(s.mission_seq, s.mission_items, s.mission_state, int(s.in_auto))
        )

    def _gimbal(self, s: VehicleSnapshot) -> None:
        yaw_local = self.estimate.local_heading_deg(s.gimbal_earth_yaw_deg)
        q = euler_quaternion(0.0, s.gimbal_pitch_deg, yaw_local)
        flags = M.GIMBAL_DEVICE_FLAGS_YAW_IN_EARTH_FRAME
        nan = float("nan")
        self.send(
            self.mav.gimbal_device_attitude_status_encode(
                0, 0, s.boot_ms, flags, q, nan, nan, nan, 0, nan, nan, 1
            )
        )

    def _home(self, s: VehicleSnapshot) -> None:
        e = self.estimate
        g = e.global_from_map(e.home_m)
        local = e.local_from_map(e.home_m)
        lat, lon, alt = g if g is not None else (0.0, 0.0, 0.0)
        if g is None and e.gps_denied:
            return
        self.send(
            self.mav.home_position_encode(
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

    def _origin(self, s: VehicleSnapshot) -> None:
        e = self.estimate
        o = e.origin
        if o is None:
            return
        self.send(
            self.mav.gps_global_origin_encode(
                round(o.origin_lat_deg * 1e7), round(o.origin_lon_deg * 1e7), round(o.origin_alt_m * 1000)
            )
        )

    def _version(self, s: VehicleSnapshot) -> None:
        caps = (
            M.MAV_PROTOCOL_CAPABILITY_MISSION_INT
            | M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
            | M.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
            | M.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
            | M.MAV_PROTOCOL_CAPABILITY_FTP
            | M.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
            | M.MAV_PROTOCOL_CAPABILITY_MAVLINK2
        )
        self.send(
            self.mav.autopilot_version_encode(caps, 0, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, self.sysid)
        )

    def payload_message(self, component: int, msg_id: int, index: int) -> bool:
        """REQUEST_MESSAGE to the camera or the LiDAR: its capture status, or an image's
        CAMERA_IMAGE_CAPTURED again (the way a GCS recovers one lost on the link)."""
        s = self.snapshot()
        count = s.scans_taken if component == LIDAR_COMPONENT else s.photos_taken
        msg = self.captures[component].answer_request(
            self.encoders[component], s.boot_ms, count, msg_id, index
        )
        if msg is not None:
            self.send(msg, component)
        return msg is not None

    def item_reached(self, seq: int) -> None:
        """MISSION_ITEM_REACHED, and the vehicle's log of it (for tests)."""
        self.reached_log.append(seq)
        self.send(self.mav.mission_item_reached_encode(seq))

    def on_timesync(self, msg) -> None:
        """Answer a GCS's TIMESYNC request (tc1 = 0) with the vehicle's clock in ns."""
        if msg.tc1 == 0:
            self.send(self.mav.timesync_encode(time.monotonic_ns(), msg.ts1))

    def image_captured(self, component: int, index: int, url: str, ok: bool) -> None:
        s, e = self.snapshot(), self.estimate
        g = e.global_from_map(s.position_m)
        rel = s.position_m[2] - e.home_m[2]
        msg = self.captures[component].captured(
            self.encoders[component],
            s.boot_ms,
            index,
            url,
            ok,
            g if g is not None else (0.0, 0.0, 0.0),
            rel,
            self.attitude_deg(s),
        )
        self.send(msg, component)
