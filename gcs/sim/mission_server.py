"""The vehicle side of the MAVLink mission protocol, as ArduPilot or PX4 behave.

Used by the simulator and as the in-process peer of the fault-injection tests. It keeps
the stored mission until an upload completes (a failed or cancelled upload leaves the
old one), re-requests an item after its own timeout, ignores duplicates of items it
holds and re-requests after a gap. With ArduPilot conventions it asks with the legacy
MISSION_REQUEST, acknowledges gaps with MAV_MISSION_INVALID_SEQUENCE, answers items that
arrive after a finished transfer with MAV_MISSION_ERROR, refuses the deprecated _INT frames
(MAV_MISSION_UNSUPPORTED_FRAME, as ArduPilot 4.0 does), stores altitudes truncated to
centimetres (and NaN as 0), and keeps its own home at item 0 of the flight plan whatever
is uploaded there, as ArduCopter and ArduPlane 4.0.7 SITL were seen to do. With
``legacy_fence`` it refuses fences (MAV_MISSION_UNSUPPORTED), as ArduPlane 4.0 does; the
simulator then serves them as FENCE_POINTs (``gcs.sim.legacy_points``); ``legacy_rally``
does the same for rally points (ArduPilot before 4.0).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

from gcs.command_frames import has_position
from gcs.conventions import Autopilot, centimetres_truncated
from gcs.mavlink import mavlink
from gcs.mission_wire import item_from_message, item_message
from missions.items import FRAME_OF_DEPRECATED_INT, MissionItem, deg_e7

REQUEST_TIMEOUT_S = 0.25
MAX_REQUEST_RETRIES = 30


@dataclass
class _Receiving:
    mission_type: int
    count: int
    gcs: tuple[int, int]
    items: list[MissionItem] = field(default_factory=list)
    last_request_s: float = 0.0
    retries: int = 0


class MissionStore:
    """Stored missions per type, and the protocol state machine that changes them."""

    def __init__(
        self,
        conn,
        conventions: Autopilot = Autopilot.PX4,
        capacity: int = 10_000,
        home=None,
        legacy_fence: bool = False,
        legacy_rally: bool = False,
        refused_commands: frozenset[int] = frozenset(),
    ) -> None:
        """``home``: a callable giving the vehicle's (lat, lon, alt AMSL), or None for none yet."""
        self.conn = conn
        self.conventions = conventions
        self.capacity = capacity
        self.home = home
        self.legacy_types = {mavlink.MAV_MISSION_TYPE_FENCE} if legacy_fence else set()
        if legacy_rally:
            self.legacy_types.add(mavlink.MAV_MISSION_TYPE_RALLY)
        self.refused_commands = refused_commands
        self.missions: dict[int, list[MissionItem]] = {t: [] for t in (0, 1, 2)}
        self.uploads_completed = 0
        self._rx: _Receiving | None = None
        self.on_mission_changed = None  # callback(mission_type)
        self._handlers = {
            "MISSION_COUNT": self._on_count,
            "MISSION_ITEM_INT": self._on_item,
            "MISSION_ITEM": self._on_item,
            "MISSION_REQUEST_LIST": self._on_request_list,
            "MISSION_REQUEST_INT": self._on_request,
            "MISSION_REQUEST": self._on_request,
            "MISSION_CLEAR_ALL": self._on_clear,
            "MISSION_ACK": self._on_ack,
        }

    # --- incoming -----------------------------------------------------------------------
    def handle(self, msg) -> bool:
        """Process a mission-protocol message; False if it was not one."""
        kind = msg.get_type()
        handler = self._handlers.get(kind)
        if handler is None:
            return False
        if getattr(msg, "target_system", self.conn.mav.srcSystem) not in (0, self.conn.mav.srcSystem):
            return True
        handler(msg)
        return True

    def tick(self) -> None:
        """Re-request the expected item when the GCS's answer is overdue."""
        rx = self._rx
        if rx is None or time.monotonic() - rx.last_request_s < REQUEST_TIMEOUT_S:
            return
        rx.retries += 1
        if rx.retries > MAX_REQUEST_RETRIES:
            self._ack(rx.gcs, mavlink.MAV_MISSION_OPERATION_CANCELLED, rx.mission_type)
            self._rx = None
            return
        self._request(len(rx.items))

    def _src(self, msg) -> tuple[int, int]:
        return msg.get_srcSystem(), msg.get_srcComponent()

    def _ack(self, gcs, result: int, mission_type: int) -> None:
        self.conn.mav.mission_ack_send(gcs[0], gcs[1], result, mission_type)

    def _request(self, seq: int) -> None:
        rx = self._rx
        if rx is None:
            return
        rx.last_request_s = time.monotonic()
        if self.conventions == Autopilot.ARDUPILOT:
            # ArduPilot still asks with the legacy MISSION_REQUEST (and takes MISSION_ITEM_INT)
            self.conn.mav.mission_request_send(rx.gcs[0], rx.gcs[1], seq, rx.mission_type)
        else:
            self.conn.mav.mission_request_int_send(rx.gcs[0], rx.gcs[1], seq, rx.mission_type)

    def _on_count(self, msg) -> None:
        mtype = getattr(msg, "mission_type", 0)
        if mtype in self.legacy_types:
            self._ack(self._src(msg), mavlink.MAV_MISSION_UNSUPPORTED, mtype)
            return
        if msg.count > self.capacity:
            self._ack(self._src(msg), mavlink.MAV_MISSION_NO_SPACE, mtype)
            return
        if msg.count == 0:
            self._store(mtype, [])
            self._ack(self._src(msg), mavlink.MAV_MISSION_ACCEPTED, mtype)
            return
        # a new COUNT restarts the transfer (it is also how a GCS retries a lost request)
        self._rx = _Receiving(mtype, msg.count, self._src(msg))
        self._request(0)

    def _on_item(self, msg) -> None:
        rx = self._rx
        mtype = getattr(msg, "mission_type", 0)
        if rx is None or mtype != rx.mission_type:
            if self.conventions == Autopilot.ARDUPILOT:
                self._ack(self._src(msg), mavlink.MAV_MISSION_ERROR, mtype)
            return
        expected = len(rx.items)
        if msg.seq < expected:
            return  # a duplicate of an item already stored; the request timer covers losses
        if msg.seq > expected:
            if self.conventions == Autopilot.ARDUPILOT:
                self._ack(rx.gcs, mavlink.MAV_MISSION_INVALID_SEQUENCE, mtype)
            self._request(expected)
            return
        if self.conventions == Autopilot.ARDUPILOT and msg.frame in FRAME_OF_DEPRECATED_INT:
            self._rx = None
            self._ack(rx.gcs, mavlink.MAV_MISSION_UNSUPPORTED_FRAME, mtype)
            return
        if msg.command in self.refused_commands:
            self._rx = None
            self._ack(rx.gcs, mavlink.MAV_MISSION_UNSUPPORTED, mtype)
            return
        params = (msg.param1, msg.param2, msg.param3, msg.param4)
        if self.conventions == Autopilot.ARDUPILOT and any(math.isnan(v) for v in params):
            # ArduPlane 4.0.7 SITL dies of a floating-point exception on such an item; the
            # simulator refuses it instead, so a GCS that sends NaN to ArduPilot fails fast
            self._rx = None
            first = next(k for k, v in enumerate(params) if math.isnan(v))
            self._ack(rx.gcs, mavlink.MAV_MISSION_INVALID_PARAM1 + first, mtype)
            return
        rx.items.append(self._stored(msg))
        rx.retries = 0
        if len(rx.items) < rx.count:
            self._request(len(rx.items))
            return
        self._store(mtype, rx.items)
        self._rx = None
        self.uploads_completed += 1
        self._ack(rx.gcs, mavlink.MAV_MISSION_ACCEPTED, mtype)

    def _stored(self, msg) -> MissionItem:
        item = item_from_message(msg)
        # a command without a position keeps no frame: ArduPilot returns its default, 0
        # (GLOBAL), PX4 MAV_FRAME_MISSION (gcs.command_frames)
        if self.conventions != Autopilot.ARDUPILOT:
            if has_position(item.command):
                return item
            return dataclasses.replace(item, frame=mavlink.MAV_FRAME_MISSION)
        # ArduPilot stores altitude as int32 centimetres (truncated) and cannot store NaN;
        # of DO_MOUNT_CONTROL it keeps the angles and not the mode (param 7)
        params = [0.0 if math.isnan(p) else p for p in item.params()]
        z = 0.0 if item.command == mavlink.MAV_CMD_DO_MOUNT_CONTROL else centimetres_truncated(item.z)
        return MissionItem(
            item.command,
            item.frame if has_position(item.command) else mavlink.MAV_FRAME_GLOBAL,
            *params,
            x=item.x,
            y=item.y,
            z=z,
            autocontinue=item.autocontinue,
        )

    def _home_item(self) -> MissionItem:
        """What ArduPilot returns at seq 0: its own home (0, 0 before it has one)."""
        home = self.home() if self.home is not None else None
        lat, lon, alt = home if home is not None else (0.0, 0.0, 0.0)
        return MissionItem(
            mavlink.MAV_CMD_NAV_WAYPOINT, mavlink.MAV_FRAME_GLOBAL, x=deg_e7(lat), y=deg_e7(lon), z=alt
        )

    def _store(self, mission_type: int, items: list[MissionItem]) -> None:
        self.missions[mission_type] = list(items)
        if self.on_mission_changed is not None:
            self.on_mission_changed(mission_type)

    def _on_request_list(self, msg) -> None:
        mtype = getattr(msg, "mission_type", 0)
        gcs = self._src(msg)
        self.conn.mav.mission_count_send(gcs[0], gcs[1], len(self.missions.get(mtype, [])), mtype)

    def _on_request(self, msg) -> None:
        mtype = getattr(msg, "mission_type", 0)
        items = self.missions.get(mtype, [])
        gcs = self._src(msg)
        if not 0 <= msg.seq < len(items):
            self._ack(gcs, mavlink.MAV_MISSION_INVALID_SEQUENCE, mtype)
            return
        item = items[msg.seq]
        if (
            self.conventions == Autopilot.ARDUPILOT
            and msg.seq == 0
            and mtype == mavlink.MAV_MISSION_TYPE_MISSION
        ):
            item = self._home_item()
        self.conn.mav.send(item_message(self.conn.mav, gcs[0], gcs[1], msg.seq, item, mtype))

    def _on_clear(self, msg) -> None:
        mtype = getattr(msg, "mission_type", 0)
        if mtype == mavlink.MAV_MISSION_TYPE_ALL:
            for t in self.missions:
                self._store(t, [])
        else:
            self._store(mtype, [])
        self._ack(self._src(msg), mavlink.MAV_MISSION_ACCEPTED, mtype)

    def _on_ack(self, msg) -> None:
        rx = self._rx
        if rx is not None and msg.type == mavlink.MAV_MISSION_OPERATION_CANCELLED:
            self._rx = None  # the stored mission stays as it was
