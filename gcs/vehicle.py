"""One vehicle as the procedures and the terminal UI see it: a ``Vehicle`` over a shared
link, with its telemetry, commands, mission transfer and file transfer.

The facade owns nothing it cannot close: ``Vehicle.connect`` opens the link (signed when
a key is given), waits for the vehicle's heartbeat, and ``close`` stops the telemetry and
the link. The protocol clients stay reachable (``vehicle.commands``, ``vehicle.missions``,
``vehicle.ftp``, ``vehicle.scans``) for what the shortcuts here do not cover.
"""

from __future__ import annotations

import contextlib
import math
import threading
import time
from pathlib import Path

from gcs import flight_modes
from gcs.commands import CommandAck, CommandClient, CommandError
from gcs.conventions import Autopilot
from gcs.ftp import FtpClient
from gcs.gcs_failsafe import GcsFailsafe, read_gcs_failsafe
from gcs.link import Link, VehicleInfo
from gcs.mavlink import mavlink
from gcs.mission_transfer import MissionClient
from gcs.scan_capture import ScanCapture
from gcs.telemetry import Telemetry, VehicleState
from missions.behaviour import Behaviour
from missions.items import Mission

STREAM_REQUEST_TRIES = 8
STREAM_REQUEST_WAIT_S = 1.5
LAND_OVER_TOLERANCE_M = 0.1  # ArduCopter's LAND holds where it starts: 0.3 m had landed 0.3 m off


class Vehicle:
    def __init__(
        self, link: Link, info: VehicleInfo, autopilot: str | None = None, owns_link: bool = False
    ) -> None:
        self.link, self.info, self._owns_link = link, info, owns_link
        self.telemetry = Telemetry(link, info.system_id)
        self.missions = MissionClient(link, info, autopilot)
        self.commands = CommandClient(link, info.system_id, info.component_id, conventions=self.missions.conv)
        self.ftp = FtpClient(link, info.system_id, info.component_id)
        self.scans = ScanCapture(link, info.system_id, self.commands, self.ftp)
        self.capture_scan = self.scans.capture  # a LiDAR scan triggered, announced, downloaded
        self.failsafe: GcsFailsafe | None = None  # the last gcs_failsafe() read
        # what the last mode command this GCS had accepted asked for (flight_modes'
        # behaviours): a vehicle left in RTL by our own command is not in a failsafe
        self.commanded_behaviour: Behaviour | None = None

    @classmethod
    def connect(
        cls,
        url: str,
        signing_key: bytes | None = None,
        wait_s: float = 10.0,
        system_id: int | None = None,
        autopilot: str | None = None,
        stream_hz: float = 4.0,
        heartbeat_hz: float = 1.0,
        **link_options,
    ) -> Vehicle:
        """``system_id``: the vehicle's (needed where several share the link);
        ``heartbeat_hz``: the GCS heartbeat's rate; a SITL sped up N times needs N Hz to
        see the 1 Hz a real vehicle sees (its GCS failsafe counts simulated seconds).
        ``link_options`` go to ``Link.open``: this GCS's own ``system_id`` is
        ``source_system`` here, then ``tlog_path``, ``tlog_append``, ``forward_urls``
        (other ground stations sharing the link), ``notify``."""
        if "source_system" in link_options:
            link_options["system_id"] = link_options.pop("source_system")
        link = Link.open(url, signing_key=signing_key, heartbeat_hz=heartbeat_hz, **link_options)
        try:
            info = link.the_vehicle(wait_s, system_id)
        except BaseException:
            link.close()
            raise
        vehicle = cls(link, info, autopilot, owns_link=True)
        if stream_hz > 0:
            vehicle.request_streams(stream_hz)
        return vehicle

    def request_streams(self, rate_hz: float = 4.0) -> None:
        """Ask for telemetry on a fresh link, as MAVProxy and QGC do: ArduPilot streams only
        what its SRn_ parameters say (nothing but HEARTBEAT on SITL's SERIAL0 by default),
        so every stream group is requested (REQUEST_DATA_STREAM, which 4.0 and today's
        ArduPilot both honour) and EXTENDED_SYS_STATE (landed state), which no group holds,
        by SET_MESSAGE_INTERVAL. PX4 streams by default and is left alone."""
        if self.info.autopilot_name is not Autopilot.ARDUPILOT:
            return
        request = self.link.mav.request_data_stream_encode(
            self.info.system_id, self.info.component_id, mavlink.MAV_DATA_STREAM_ALL, round(rate_hz), 1
        )
        self.link.send(request)
        # REQUEST_DATA_STREAM has no answer but the streams: a lost one is sent again until
        # they flow (a lossy radio at connect had left the GCS with heartbeats only)
        resend = (self.link, self.info.system_id, request)
        threading.Thread(target=_resend_until_streams_flow, args=resend, daemon=True).start()
        with contextlib.suppress(CommandError):
            self.commands.long(
                mavlink.MAV_CMD_SET_MESSAGE_INTERVAL,
                float(mavlink.MAVLINK_MSG_ID_EXTENDED_SYS_STATE),
                1e6 / rate_hz,
            )
        # HOME_POSITION is in no stream group: asked once (4.0 answers GET_HOME_POSITION),
        # not waited for; the flight picture's distance from home reads it when it comes
        self.link.send(
            self.link.mav.command_long_encode(
                self.info.system_id, self.info.component_id, mavlink.MAV_CMD_GET_HOME_POSITION, 0, *[0.0] * 7
            )
        )

    def close(self) -> None:
        self.telemetry.close()
        if self._owns_link:
            self.link.close()

    def __enter__(self) -> Vehicle:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def state(self) -> VehicleState:
        return self.telemetry.snapshot()

    def arm(self, force: bool = False) -> CommandAck:
        return self.commands.arm(force)

    def disarm(self, force: bool = False) -> CommandAck:
        return self.commands.disarm(force)

    def takeoff(self, altitude_m: float) -> CommandAck:
        return self.commands.takeoff(altitude_m)

    def land(self) -> CommandAck:
        ack = self.commands.land()
        self.commanded_behaviour = flight_modes.LAND
        return ack

    @property
    def autopilot(self) -> Autopilot:
        """Whose conventions it follows (from its heartbeat)."""
        return self.missions.conventions

    def land_local(self, north_m: float, east_m: float, timeout_s: float = 60.0) -> CommandAck:
        """Land at a point of the vehicle's own local frame.

        NAV_LAND_LOCAL where the autopilot carries it out; ArduCopter has no such command
        (4.0.7 answers UNSUPPORTED), so there the vehicle is flown over the point in GUIDED
        at its present height (waiting up to ``timeout_s`` if it is not there yet) and lands
        in LAND mode, which holds the horizontal position it starts from."""
        if self.missions.conv.lands_at_local_point:
            return self.commands.land_local(north_m, east_m)
        n, e, d = self.state.local_ned_m
        if not all(map(math.isfinite, (n, e, d))):
            raise CommandError("land at a local point: the vehicle reports no local position")
        if math.hypot(n - north_m, e - east_m) > LAND_OVER_TOLERANCE_M:
            self.set_behaviour(flight_modes.GUIDED)
            deadline = time.monotonic() + timeout_s
            while True:
                self.goto_local(north_m, east_m, d)
                time.sleep(0.2)
                sn, se, _ = self.state.local_ned_m
                if math.hypot(sn - north_m, se - east_m) <= LAND_OVER_TOLERANCE_M:
                    break
                if time.monotonic() > deadline:
                    raise CommandError(
                        f"landing: not over ({north_m:.1f}, {east_m:.1f}) within {timeout_s:g} s"
                    )
        return self.set_behaviour(flight_modes.LAND)

    def firmware(self) -> tuple[int, int, int] | None:
        """The autopilot's release (AUTOPILOT_VERSION), asked once; None if it does not say."""
        from gcs.firmware_support import firmware_version

        if self.missions.firmware is None:
            self.missions.firmware = firmware_version(self.link, self.info)
        return self.missions.firmware

    def set_roi(self, lat_deg: float, lon_deg: float, alt_amsl_m: float) -> CommandAck:
        """Point the camera at a location (DO_SET_ROI_LOCATION), in the vehicle's own lat/lon."""
        return self.commands.set_roi(lat_deg, lon_deg, alt_amsl_m)

    def set_mode(self, name: str) -> CommandAck:
        """Switch to a flight mode by its name on this vehicle's autopilot (GUIDED, LOITER, ...)."""
        mode = flight_modes.mode_named(self.info.autopilot_name, self.info.mav_type, name)
        ack = self.commands.set_mode(mode)
        self.commanded_behaviour = mode.behaviour
        return ack

    def set_behaviour(self, behaviour: Behaviour | str) -> CommandAck:
        """Switch to the mode this autopilot uses to hold, guide, return, land (``flight_modes``)."""
        name = flight_modes.standard_mode_name(self.info.autopilot_name, self.info.mav_type, behaviour)
        return self.set_mode(name)

    def hold(self) -> CommandAck:
        return self.set_behaviour(flight_modes.HOLD)

    def gcs_failsafe(self) -> GcsFailsafe:
        """What the vehicle will do by itself if this GCS goes silent (``gcs.gcs_failsafe``),
        read from its parameters; the last reading stays in ``failsafe`` for the screens."""
        self.failsafe = read_gcs_failsafe(self.link, self.info)
        return self.failsafe

    def return_to_launch(self) -> CommandAck:
        ack = self.commands.return_to_launch()
        self.commanded_behaviour = flight_modes.RTL
        return ack

    def mission_start(self) -> CommandAck:
        return self.commands.mission_start()

    def goto_local(self, north_m: float, east_m: float, down_m: float, yaw_deg: float | None = None) -> None:
        """A guided position target in the vehicle's own local frame (LOCAL_NED; no ACK
        exists), facing ``yaw_deg`` (clockwise from the frame's north) if given."""
        # use position (and yaw) only: ignore velocity, acceleration, force, yaw rate
        ignore = 0b0000_1111_1111_1000 if yaw_deg is None else 0b0000_1011_1111_1000
        self.link.send(
            self.link.mav.set_position_target_local_ned_encode(
                0,
                self.info.system_id,
                self.info.component_id,
                mavlink.MAV_FRAME_LOCAL_NED,
                ignore,
                north_m,
                east_m,
                down_m,
                0,
                0,
                0,
                0,
                0,
                0,
                math.radians(yaw_deg) if yaw_deg is not None else 0,
                0,
            )
        )

    def set_origin(self, lat_deg: float, lon_deg: float, alt_amsl_m: float) -> None:
        """Tell a GPS-denied vehicle where its local frame's origin is (SET_GPS_GLOBAL_ORIGIN)."""
        self.link.send(
            self.link.mav.set_gps_global_origin_encode(
                self.info.system_id, round(lat_deg * 1e7), round(lon_deg * 1e7), round(alt_amsl_m * 1000)
            )
        )

    def upload(self, mission: Mission, progress=None, allow_empty: bool = False):
        """Upload and verify ``mission``; an empty one is refused unless ``allow_empty``."""
        return self.missions.upload(mission, progress=progress, allow_empty=allow_empty)

    def download_file(self, remote: str, local_dir: str | Path, progress=None) -> Path:
        return self.ftp.download(remote, local_dir, progress=progress)


def _resend_until_streams_flow(
    link: Link, system_id: int, request, tries: int = STREAM_REQUEST_TRIES
) -> None:
    """Send ``request`` again every STREAM_REQUEST_WAIT_S until a stream from ``system_id``
    arrives, at most ``tries`` times."""
    sub = link.subscribe({"ATTITUDE", "SYS_STATUS", "GLOBAL_POSITION_INT", "LOCAL_POSITION_NED"})
    try:
        for _ in range(tries):
            msg = sub.get(STREAM_REQUEST_WAIT_S)
            while msg is not None and msg.get_srcSystem() != system_id:
                msg = sub.get(STREAM_REQUEST_WAIT_S)
            if msg is not None:
                return
            with contextlib.suppress(OSError):
                link.send(request)
    finally:
        link.unsubscribe(sub)
