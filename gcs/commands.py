"""MAVLink commands with acknowledgement (https://mavlink.io/en/services/command.html).

``CommandClient.long`` sends COMMAND_LONG and waits for the COMMAND_ACK of that command
from that vehicle; on a timeout it resends with the confirmation counter incremented (as
the spec asks, so the vehicle can tell a retry from a new command). MAV_RESULT_IN_PROGRESS
is not an answer: it resets the clock (progress is reported) until the final result or
``in_progress_timeout_s``. ``CommandClient.int_`` sends COMMAND_INT, which carries a
position as integers and has no confirmation field; it is retried the same way. Any
result but ACCEPTED raises ``CommandError`` naming the command and the result in words.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

from gcs.conventions import Autopilot, Conventions
from gcs.flight_modes import FlightMode
from gcs.link import Link
from gcs.mavlink import enum_name, mavlink
from planning.errors import ExitCode, VantageError


class CommandError(VantageError):
    """The vehicle refused a command, or never acknowledged it. ``reason``: what the
    vehicle said about it in a STATUSTEXT (ArduPilot's "Takeoff: switch to GUIDED first"
    comes beside a bare MAV_RESULT_FAILED), also at the end of the message."""

    exit_code = ExitCode.COMMAND_REFUSED

    def __init__(self, message: str, result: int | None = None, reason: str | None = None) -> None:
        super().__init__(f"{message} (the vehicle: {reason})" if reason else message)
        self.result, self.reason = result, reason

    @property
    def may_pass(self) -> bool:
        """Refused for now (its checks failed, or it is busy), not for good: worth asking again."""
        return self.result in (mavlink.MAV_RESULT_TEMPORARILY_REJECTED, mavlink.MAV_RESULT_FAILED)


@dataclass(frozen=True)
class CommandAck:
    command: int
    result: int
    progress: int
    result_param2: int
    attempts: int

    @property
    def result_name(self) -> str:
        return enum_name("MAV_RESULT", self.result)


REASON_GRACE_S = 0.2  # a refusal's STATUSTEXT may come just after its ACK


def _text_within(sub, sysid: int, wait_s: float) -> str | None:
    """The first STATUSTEXT from ``sysid`` within ``wait_s`` (None if none comes)."""
    deadline = time.monotonic() + wait_s
    while (left := deadline - time.monotonic()) > 0:
        msg = sub.get(left)
        text = msg is not None and msg.get_type() == "STATUSTEXT" and msg.get_srcSystem() == sysid
        if text and _is_a_warning(msg):
            return msg.text
    return None


def _is_a_warning(msg) -> bool:
    """A refusal's text is a warning or worse (ArduPilot's "PreArm: ..." is critical); an
    info line that happens to come meanwhile ("EKF3 IMU0 is using GPS") is not a reason."""
    return msg.severity <= mavlink.MAV_SEVERITY_WARNING


def command_name(command: int) -> str:
    return enum_name("MAV_CMD", command)


class CommandClient:
    def __init__(
        self,
        link: Link,
        target_system: int = 1,
        target_component: int = 1,
        timeout_s: float = 1.0,
        retries: int = 4,
        in_progress_timeout_s: float = 30.0,
        conventions: Conventions | None = None,
    ) -> None:
        self.link, self.sysid, self.compid = link, target_system, target_component
        self.conv = conventions or Conventions.of(Autopilot.OTHER)
        self.timeout_s, self.retries, self.in_progress_timeout_s = timeout_s, retries, in_progress_timeout_s

    def _wait(self, sub, command: int, send: Callable[[int], None], progress) -> CommandAck:
        """Until the ACK; ``sub`` carries COMMAND_ACK and STATUSTEXT, and the vehicle's last
        text since the command was sent (or within ``REASON_GRACE_S`` after a refusal) is
        the refusal's reason."""
        attempt = 0
        texts: list[str] = []
        send(attempt)
        deadline = time.monotonic() + self.timeout_s
        while True:
            left = deadline - time.monotonic()
            msg = sub.get(max(left, 0.0)) if left > 0 else None
            if msg is None:
                if time.monotonic() < deadline:
                    continue
                attempt += 1
                if attempt > self.retries:
                    raise CommandError(
                        f"{command_name(command)}: no COMMAND_ACK from vehicle {self.sysid} after "
                        f"{attempt} tries" + self.link.signing_hint(self.sysid)
                    )
                send(attempt)
                deadline = time.monotonic() + self.timeout_s
                continue
            if msg.get_srcSystem() != self.sysid:
                continue
            if msg.get_type() == "STATUSTEXT":
                if _is_a_warning(msg):
                    texts.append(msg.text)
                continue
            if msg.command != command:
                continue
            if getattr(msg, "target_system", 0) not in (0, self.link.mav.srcSystem):
                continue
            ack = CommandAck(
                command,
                msg.result,
                getattr(msg, "progress", 0),
                getattr(msg, "result_param2", 0),
                attempt + 1,
            )
            if msg.result == mavlink.MAV_RESULT_IN_PROGRESS:
                if progress is not None:
                    progress(ack.progress)
                deadline = time.monotonic() + self.in_progress_timeout_s
                continue
            if msg.result != mavlink.MAV_RESULT_ACCEPTED:
                reason = texts[-1] if texts else _text_within(sub, self.sysid, REASON_GRACE_S)
                raise CommandError(f"{command_name(command)}: {ack.result_name}", msg.result, reason)
            return ack

    def long(self, command: int, *params: float, progress=None, component: int | None = None) -> CommandAck:
        """COMMAND_LONG to the vehicle's autopilot, or to another of its ``component``s."""
        compid = self.compid if component is None else component
        p = self._params([float(v) for v in params] + [0.0] * (7 - len(params)))
        if len(p) != 7:
            raise ValueError("COMMAND_LONG takes at most 7 parameters")
        sub = self.link.subscribe({"COMMAND_ACK", "STATUSTEXT"})
        try:

            def send(confirmation: int) -> None:
                self.link.send(
                    self.link.mav.command_long_encode(self.sysid, compid, command, min(confirmation, 255), *p)
                )

            return self._wait(sub, command, send, progress)
        finally:
            self.link.unsubscribe(sub)

    def _params(self, values: list[float]) -> list[float]:
        if self.conv.takes_nan:
            return values
        return [0.0 if math.isnan(v) else v for v in values]

    def int_(
        self,
        command: int,
        frame: int,
        p1: float = 0.0,
        p2: float = 0.0,
        p3: float = 0.0,
        p4: float = 0.0,
        x: int = 0,
        y: int = 0,
        z: float = 0.0,
        progress=None,
    ) -> CommandAck:
        sub = self.link.subscribe({"COMMAND_ACK", "STATUSTEXT"})
        try:
            q1, q2, q3, q4, qz = self._params([p1, p2, p3, p4, z])

            def send(_attempt: int) -> None:
                self.link.send(
                    self.link.mav.command_int_encode(
                        self.sysid, self.compid, frame, command, 0, 0, q1, q2, q3, q4, x, y, qz
                    )
                )

            return self._wait(sub, command, send, progress)
        finally:
            self.link.unsubscribe(sub)

    # -- the commands the procedures use --------------------------------------------------
    def arm(self, force: bool = False) -> CommandAck:
        return self.long(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1.0, 21196.0 if force else 0.0)

    def disarm(self, force: bool = False) -> CommandAck:
        return self.long(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0.0, 21196.0 if force else 0.0)

    def takeoff(self, altitude_m: float) -> CommandAck:
        nan = float("nan")
        return self.long(mavlink.MAV_CMD_NAV_TAKEOFF, 0.0, 0.0, 0.0, nan, nan, nan, altitude_m)

    def land(self) -> CommandAck:
        nan = float("nan")
        return self.long(mavlink.MAV_CMD_NAV_LAND, 0.0, 0.0, 0.0, nan, nan, nan, nan)

    def mission_start(self, first: int = 0, last: int = 0) -> CommandAck:
        return self.long(mavlink.MAV_CMD_MISSION_START, float(first), float(last))

    def set_mode(self, mode: FlightMode) -> CommandAck:
        """DO_SET_MODE with the custom-mode flag: ArduPilot reads param 2, PX4 params 2 and 3."""
        return self.long(
            mavlink.MAV_CMD_DO_SET_MODE,
            float(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED),
            float(mode.main_mode),
            float(mode.sub_mode),
        )

    def return_to_launch(self) -> CommandAck:
        return self.long(mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH)

    def reposition(
        self, lat_deg: float, lon_deg: float, alt_rel_m: float, speed_m_s: float = -1.0
    ) -> CommandAck:
        """DO_REPOSITION as COMMAND_INT (altitude above home), switching to the guided mode."""
        return self.int_(
            mavlink.MAV_CMD_DO_REPOSITION,
            mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            speed_m_s,
            float(mavlink.MAV_DO_REPOSITION_FLAGS_CHANGE_MODE),
            0.0,
            float("nan"),
            round(lat_deg * 1e7),
            round(lon_deg * 1e7),
            alt_rel_m,
        )

    def land_local(self, north_m: float, east_m: float) -> CommandAck:
        """NAV_LAND_LOCAL: land at a point of the vehicle's local frame (param 6 x north, param 5 y east)."""
        nan = float("nan")
        return self.long(mavlink.MAV_CMD_NAV_LAND_LOCAL, 0.0, 0.0, 0.0, nan, east_m, north_m, 0.0)

    def set_roi(self, lat_deg: float, lon_deg: float, alt_amsl_m: float) -> CommandAck:
        return self.int_(
            mavlink.MAV_CMD_DO_SET_ROI_LOCATION,
            mavlink.MAV_FRAME_GLOBAL_INT,
            x=round(lat_deg * 1e7),
            y=round(lon_deg * 1e7),
            z=alt_amsl_m,
        )

    def gimbal_pitch_yaw(self, pitch_deg: float, yaw_deg: float) -> CommandAck:
        nan = float("nan")
        return self.long(mavlink.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW, pitch_deg, yaw_deg, nan, nan, 0.0)

    def image_start_capture(self, component: int, interval_s: float = 0.0, count: int = 1) -> CommandAck:
        """IMAGE_START_CAPTURE addressed to a camera component (e.g. the LiDAR's)."""
        return self.long(
            mavlink.MAV_CMD_IMAGE_START_CAPTURE, 0.0, interval_s, float(count), component=component
        )
