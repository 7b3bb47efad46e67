"""The simulated vehicle's side of MAVLink's command protocol, the peer of
``gcs.commands``: COMMAND_LONG and COMMAND_INT in, one COMMAND_ACK out (from the
component addressed), and the same handlers for a mission's DO items; also what a GCS
commands outside COMMAND_* (SET_MODE, guided setpoints, the EKF origin).

One handler per command, looked up in a table (``HANDLERS``), each answering a
(MAV_RESULT, text) pair; a text is also sent as the autopilot's STATUSTEXT, as ArduPilot
explains a refusal.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from gcs import flight_modes as fm
from gcs.mavlink import LIDAR_COMPONENT, mavlink
from gcs.sim.components import CAMERA_COMPONENT, send_autopilot_version
from gcs.sim.payload_commands import ACCEPTED, Answer, PayloadCommands, answer_of
from gcs.sim.target_frames import UnsupportedFrame
from missions.autopilot import Autopilot

if TYPE_CHECKING:
    from gcs.sim.vehicle import SimVehicle

M = mavlink
FORCE_MAGIC = 21196  # param 2 of a disarm that forces it in flight


class CommandServer:
    def __init__(self, vehicle: SimVehicle) -> None:
        self.v = vehicle
        self.retry = False  # the command being handled is a retry (confirmation > 0)
        self.payloads = PayloadCommands(vehicle, lambda: self.retry)
        self.handlers: dict[int, Callable[[list[float], int], Answer]] = {
            M.MAV_CMD_COMPONENT_ARM_DISARM: self._arm_disarm,
            M.MAV_CMD_DO_SET_MODE: self._set_mode,
            M.MAV_CMD_NAV_TAKEOFF: lambda p, _f: self._takeoff(p[6]),
            M.MAV_CMD_MISSION_START: self._mission_start,
            M.MAV_CMD_NAV_LAND: self._land,
            M.MAV_CMD_NAV_LAND_LOCAL: self._land_local,
            M.MAV_CMD_NAV_RETURN_TO_LAUNCH: lambda _p, _f: self._standard_mode(fm.RTL, "commanded"),
            M.MAV_CMD_DO_REPOSITION: self._reposition,
            M.MAV_CMD_DO_PAUSE_CONTINUE: lambda p, _f: (
                self._standard_mode(fm.HOLD, "pause")
                if int(p[0]) == 0
                else self._standard_mode(fm.AUTO, "continue")
            ),
            M.MAV_CMD_DO_CHANGE_SPEED: self._change_speed,
            M.MAV_CMD_REQUEST_MESSAGE: lambda p, _f: answer_of(self.v.streams.send_by_id(int(p[0]))),
            M.MAV_CMD_SET_MESSAGE_INTERVAL: lambda p, _f: answer_of(
                self.v.streams.set_interval(int(p[0]), p[1])
            ),
            M.MAV_CMD_GET_HOME_POSITION: self._home_position,
            M.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: self._capabilities,
            **self.payloads.handlers,
        }

    # --- the protocol ----------------------------------------------------------------------
    def on_command_long(self, msg) -> None:
        params = [msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7]
        self._answer(msg, params, M.MAV_FRAME_GLOBAL_RELATIVE_ALT)

    def on_command_int(self, msg) -> None:
        params = [msg.param1, msg.param2, msg.param3, msg.param4, msg.x / 1e7, msg.y / 1e7, msg.z]
        self._answer(msg, params, msg.frame)

    def execute(self, command: int, p: list[float], frame: int) -> Answer:
        """Carry a command out (from a COMMAND_* message, or a mission's DO item)."""
        handler = self.handlers.get(command)
        return handler(p, frame) if handler is not None else (M.MAV_RESULT_UNSUPPORTED, "")

    def _answer(self, msg, params: list[float], frame: int) -> None:
        v, component, command = self.v, msg.target_component, msg.command
        # a retry (confirmation > 0) may be of a command already carried out whose ACK was
        # lost, or of one whose first copy was lost: the vehicle cannot tell, so, as the
        # autopilots do, it carries it out again; the two that are not idempotent (a scan,
        # a take-off) recognise their own retry
        self.retry = getattr(msg, "confirmation", 0) > 0
        if component in (CAMERA_COMPONENT, LIDAR_COMPONENT):
            result, text = self.payloads.component_command(component, command, params)
        elif (
            component in (0, 1) and v.autopilot == Autopilot.ARDUPILOT and any(math.isnan(x) for x in params)
        ):
            # ArduCopter 4.0.7 SITL dies on a NAV_TAKEOFF with NaN params; the simulator
            # refuses instead of dying, so a GCS that sends NaN to ArduPilot fails a fast test
            result, text = M.MAV_RESULT_DENIED, "NaN command parameter (ArduPilot 4.0 crashes on it)"
        elif component in (0, 1):
            result, text = self.execute(command, params, frame)
        else:
            return  # not ours: another component of this system would answer
        self.retry = False  # mission items run through the same handlers, never as retries
        if text:
            v.say(M.MAV_SEVERITY_WARNING if result != M.MAV_RESULT_ACCEPTED else M.MAV_SEVERITY_INFO, text)
        ack = v.conn.mav.command_ack_encode(
            command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
        )
        v.send(ack, component if component in v.encoders else 1)

    # --- setpoints and modes outside COMMAND_* ----------------------------------------------
    def on_set_mode(self, msg) -> None:
        v = self.v
        mode = fm.mode_of(v.autopilot, v.mav_type, msg.custom_mode)
        if mode is not None:
            v.set_mode(mode.name, "commanded")

    def on_target_local(self, msg) -> None:
        v = self.v
        if v.mode.behaviour != fm.GUIDED or not v.armed:
            return  # ArduPilot and PX4 ignore setpoints outside guided / offboard
        if msg.type_mask & 0b111:
            v.say(M.MAV_SEVERITY_WARNING, "Guided: only position targets are simulated")
            return
        try:
            target = v.frames.local_setpoint(msg.coordinate_frame, np.array([msg.x, msg.y, msg.z]))
        except UnsupportedFrame as exc:
            v.say(M.MAV_SEVERITY_WARNING, str(exc))
            return
        # bit 10 clear: the target's yaw (radians from the local frame's north) is to be flown
        use_yaw = not msg.type_mask & 0x400 and math.isfinite(msg.yaw)
        v.modes.guide_to(target, None, v.estimate.map_heading_deg(math.degrees(msg.yaw)) if use_yaw else None)

    def on_target_global(self, msg) -> None:
        v = self.v
        if v.mode.behaviour != fm.GUIDED or not v.armed or msg.type_mask & 0b111:
            return
        target = v.frames.global_target(msg.lat_int / 1e7, msg.lon_int / 1e7, msg.alt, msg.coordinate_frame)
        if target is not None:
            v.modes.guided_target = target

    def on_origin(self, msg) -> None:
        v = self.v
        v.estimate.set_origin(msg.latitude / 1e7, msg.longitude / 1e7, msg.altitude / 1000)
        v.say(M.MAV_SEVERITY_INFO, "EKF origin set")
        v.streams.send_by_id(M.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN)

    # --- flight ----------------------------------------------------------------------------
    def _standard_mode(self, behaviour: str, why: str) -> Answer:
        return self.v.set_mode(self.v.modes.standard(behaviour), why)

    def _arm_disarm(self, p: list[float], _frame: int) -> Answer:
        if p[0] >= 0.5:
            return self.v.arm()
        if not self.v.kin.on_ground and int(p[1]) != FORCE_MAGIC:
            return M.MAV_RESULT_FAILED, "Disarm: vehicle is flying"
        self.v.disarm("commanded")
        return ACCEPTED

    def _set_mode(self, p: list[float], _frame: int) -> Answer:
        mode = fm.mode_for_command(self.v.autopilot, self.v.mav_type, int(p[1]), int(p[2]))
        if mode is None or not int(p[0]) & M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            return M.MAV_RESULT_DENIED, "Mode change: unknown mode"
        return self.v.set_mode(mode.name, "commanded")

    def _takeoff(self, altitude_m: float) -> Answer:
        v, modes = self.v, self.v.modes
        if not v.armed:
            return M.MAV_RESULT_FAILED, "Takeoff: not armed"
        if not math.isfinite(altitude_m) or altitude_m <= 0:
            return M.MAV_RESULT_DENIED, "Takeoff: altitude must be positive"
        target_z = v.estimate.home_m[2] + altitude_m
        if v.autopilot == Autopilot.ARDUPILOT and not v.model.is_plane:
            if modes.mode.behaviour != fm.GUIDED:
                return M.MAV_RESULT_FAILED, "Takeoff: switch to GUIDED first"
            if not v.kin.on_ground:
                retry = self.retry and modes.takeoff_alt_m == target_z
                return ACCEPTED if retry else (M.MAV_RESULT_FAILED, "Takeoff: already flying")
            modes.takeoff_alt_m = target_z
            return ACCEPTED
        modes.takeoff_alt_m = target_z
        return self._standard_mode(fm.TAKEOFF, "takeoff")

    def _mission_start(self, p: list[float], _frame: int) -> Answer:
        if not self.v.armed:
            return M.MAV_RESULT_FAILED, "Mission start: not armed"
        result = self._standard_mode(fm.AUTO, "mission start")
        if result[0] == M.MAV_RESULT_ACCEPTED:
            self.v.modes.new_runner(int(p[0]) if p[0] > 0 else None)
        return result

    def _land(self, p: list[float], frame: int) -> Answer:
        if self.v.model.is_plane:
            return M.MAV_RESULT_UNSUPPORTED, "Land: a plane lands from its mission"
        modes = self.v.modes
        modes.land_target = None
        if math.isfinite(p[4]) and math.isfinite(p[5]) and (p[4] or p[5]):
            modes.land_target = self.v.frames.global_target(p[4], p[5], 0.0, frame)
        at = modes.land_target is not None
        return self.v.set_mode("LAND", "land at" if at else "commanded", keep_land_target=at)

    def _land_local(self, p: list[float], _frame: int) -> Answer:
        if self.v.model.is_plane:
            return M.MAV_RESULT_UNSUPPORTED, "Land: a plane lands from its mission"
        if self.v.autopilot == Autopilot.ARDUPILOT:
            return M.MAV_RESULT_UNSUPPORTED, ""  # as ArduCopter 4.0.7 SITL answers
        self.v.modes.land_target = self.v.estimate.map_from_local(np.array([p[4], p[5], 0.0]))
        return self.v.set_mode("LAND", "land at", keep_land_target=True)

    def _reposition(self, p: list[float], frame: int) -> Answer:
        v = self.v
        if not v.armed or v.kin.on_ground:
            return M.MAV_RESULT_FAILED, "Reposition: not flying"
        target = v.frames.global_target(p[4], p[5], p[6], frame)
        if target is None:
            return M.MAV_RESULT_FAILED, "Reposition: no position estimate origin"
        if v.autopilot == Autopilot.PX4:  # PX4 holds (LOITER) at the new point
            v.set_mode("LOITER", "reposition")
            v.modes.hold_point = target
            return ACCEPTED
        v.set_mode("GUIDED", "reposition")
        v.modes.guide_to(target, p[0] if p[0] > 0 else None)
        return ACCEPTED

    def _change_speed(self, p: list[float], _frame: int) -> Answer:
        self.v.modes.speed_override = p[1] if p[1] > 0 else None
        return ACCEPTED

    # --- information -----------------------------------------------------------------------
    def _home_position(self, _p: list[float], _frame: int) -> Answer:
        self.v.streams.send_by_id(M.MAVLINK_MSG_ID_HOME_POSITION)
        return ACCEPTED

    def _capabilities(self, _p: list[float], _frame: int) -> Answer:
        with self.v.send_lock:
            send_autopilot_version(self.v.conn.mav, self.v.config.firmware_version)
        return ACCEPTED
