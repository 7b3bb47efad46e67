"""A MAVLink connection the rest of the GCS shares: connection strings, heartbeat, routing.

``Link`` owns one pymavlink connection (behind ``GuardedConnection``: pymavlink is not
thread-safe), a reader thread that hands every message to the subscribers that asked for
its type, and the GCS heartbeat (``gcs.heartbeat``: vehicles and MAVSDK drop a GCS that
stops sending it). What an operator must know about the shared link is said once through
``notify`` (stderr by default, the TUI's log in the TUI): another ground station using
Vantage's own system id, a vehicle that signs while this link has no key, a heartbeat that
could not be sent. Connection strings are the ones mavutil and MAVProxy users know
(``gcs.urls``).
"""

from __future__ import annotations

import contextlib
import queue
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from gcs.conventions import Autopilot
from gcs.forwarding import Forwarder
from gcs.guarded_connection import GuardedConnection
from gcs.heartbeat import HeartbeatHealth, HeartbeatLoop, warn_on_stderr
from gcs.mavlink import GCS_COMPONENT_ID, GCS_SYSTEM_ID, mavlink
from gcs.tlog import TlogWriter
from gcs.urls import UrlRole, open_connection
from planning.errors import ExitCode, InputError, VantageError

VEHICLE_SETTLE_S = 1.1  # one heartbeat period and a little: long enough to hear every vehicle


class NoVehicleError(VantageError):
    """No vehicle heartbeat within the timeout."""

    exit_code = ExitCode.NO_VEHICLE


@dataclass(frozen=True)
class VehicleInfo:
    """Who answered: from the vehicle's HEARTBEAT."""

    system_id: int
    component_id: int
    autopilot: int
    mav_type: int

    @property
    def autopilot_name(self) -> Autopilot:
        return Autopilot.from_heartbeat(self.autopilot)

    def describe(self) -> str:
        kind = (
            mavlink.enums["MAV_TYPE"][self.mav_type].name
            if self.mav_type in mavlink.enums["MAV_TYPE"]
            else "?"
        )
        return f"{self.autopilot_name} {kind.removeprefix('MAV_TYPE_').lower()}"


class Subscription:
    """Messages of the requested types, in arrival order."""

    def __init__(self, types: frozenset[str] | None) -> None:
        self.types = types
        self._queue: queue.Queue = queue.Queue()

    def put(self, msg) -> None:
        self._queue.put(msg)

    def get(self, timeout_s: float):
        """The next message, or None after ``timeout_s``."""
        try:
            return self._queue.get(timeout=max(timeout_s, 0.0))
        except queue.Empty:
            return None

    def drain(self) -> None:
        with contextlib.suppress(queue.Empty):
            while True:
                self._queue.get_nowait()


class Link:
    """One MAVLink connection shared by every protocol client of the GCS."""

    def __init__(
        self,
        conn,
        *,
        heartbeat_hz: float = 1.0,
        name: str = "",
        tlog: TlogWriter | None = None,
        forward_to: list | None = None,
        notify: Callable[[str], None] = warn_on_stderr,
    ) -> None:
        """``forward_to``: pymavlink connections of other ground stations (``gcs.forwarding``);
        ``notify(text)``: where what the operator must know about the link is said, once."""
        self.conn = conn
        self._io = GuardedConnection(conn)
        self.tlog = tlog  # every packet in and out, as a .tlog (gcs.tlog)
        self.notify = notify
        self.name = name or getattr(conn, "address", "")
        self._said: set[str] = set()  # what notify has been told already
        self._subs_lock = threading.Lock()
        self._subs: list[Subscription] = []
        self._stop = threading.Event()
        self.vehicles: dict[int, VehicleInfo] = {}
        self._vehicle_seen = threading.Condition()
        self.rx_messages = 0
        self.rx_bad = 0
        self.rx_bad_signature = 0  # messages a key of ours refused
        self.rx_for_others = 0  # addressed to another system (a GCS we forward for): not dispatched
        self.rx_faults = 0  # exceptions pymavlink raised while reading (the reader goes on)
        self.signed_by: set[int] = set()  # systems whose messages carry a signature
        self.last_heartbeat_s: dict[int, float] = {}
        # other ground stations heard with this link's own system id: (system, component) -> type
        self.same_id_stations: dict[tuple[int, int], str] = {}
        self.forwarder = (
            Forwarder(forward_to, self.write_raw, on_message=self._note_other_station) if forward_to else None
        )
        self._reader = threading.Thread(target=self._read_loop, name=f"mavlink-rx {self.name}", daemon=True)
        self._reader.start()
        self._heartbeat = (
            HeartbeatLoop(self._send_heartbeat, 1.0 / heartbeat_hz, on_fault=notify)
            if heartbeat_hz > 0
            else None
        )

    @classmethod
    def open(
        cls,
        url: str,
        *,
        system_id: int = GCS_SYSTEM_ID,
        component_id: int = GCS_COMPONENT_ID,
        signing_key: bytes | None = None,
        heartbeat_hz: float = 1.0,
        tlog_path: str | Path | None = None,
        tlog_append: bool = False,
        forward_urls: Iterable[str] = (),
        notify: Callable[[str], None] = warn_on_stderr,
    ) -> Link:
        """``system_id``: this ground station's own (give each GCS on a link its own);
        ``tlog_path``: record the session there (``gcs.tlog``; an existing file only with
        ``tlog_append``); ``forward_urls``: other ground stations that share the link
        (``gcs.forwarding``, MAVProxy's ``--out``)."""
        tlog = TlogWriter(tlog_path, append=tlog_append, gcs_system_id=system_id) if tlog_path else None
        opened = []
        try:
            conn = open_connection(url, system_id, component_id, UrlRole.MASTER)
            opened.append(conn)
            for u in forward_urls:
                opened.append(open_connection(u, system_id, component_id, UrlRole.OUT))
        except BaseException:
            for c in opened:
                with contextlib.suppress(Exception):
                    c.close()
            if tlog is not None:
                tlog.close()
            raise
        if signing_key is not None:
            conn.setup_signing(signing_key, sign_outgoing=True)
        return cls(conn, heartbeat_hz=heartbeat_hz, name=url, tlog=tlog, forward_to=opened[1:], notify=notify)

    @property
    def mav(self):
        """The pymavlink encoder (``link.mav.mission_count_encode(...)``)."""
        return self.conn.mav

    @property
    def system_id(self) -> int:
        """This ground station's own system id."""
        return self.conn.mav.srcSystem

    @property
    def has_key(self) -> bool:
        signing = getattr(self.conn.mav, "signing", None)
        return signing is not None and bool(signing.secret_key)

    def send(self, msg) -> None:
        packet = self._io.send(msg)
        if self.tlog is not None:
            self.tlog.record(packet)

    def send_unsigned(self, msg) -> None:
        """``msg`` without a signature although the link signs: how a probe asks whether
        the vehicle still obeys an unsigned sender on this port (``gcs.signing_probe``)."""
        with self._io.locked() as conn:
            signing = conn.mav.signing
            was = signing.sign_outgoing
            signing.sign_outgoing = False
            try:
                conn.mav.send(msg)
            finally:
                signing.sign_outgoing = was
        if self.tlog is not None:
            self.tlog.record(bytes(msg.get_msgbuf()))

    def use_signing_key(self, key: bytes) -> None:
        """From now on sign what is sent with ``key`` and pass only what it signed."""
        with self._io.locked() as conn:
            conn.setup_signing(key, sign_outgoing=True)

    def write_raw(self, packet: bytes) -> None:
        """A packet another ground station sent, to the vehicle as it is (``gcs.forwarding``)."""
        with contextlib.suppress(OSError):
            self._io.write(packet)
        if self.tlog is not None:
            self.tlog.record(packet)

    def subscribe(self, types: Iterable[str] | None = None) -> Subscription:
        sub = Subscription(frozenset(types) if types is not None else None)
        with self._subs_lock:
            self._subs.append(sub)
        return sub

    def unsubscribe(self, sub: Subscription) -> None:
        with self._subs_lock:
            if sub in self._subs:
                self._subs.remove(sub)

    def wait_vehicle(self, timeout_s: float = 10.0, system_id: int | None = None) -> VehicleInfo:
        """The first vehicle (autopilot) heard, or the one with ``system_id``."""
        deadline = time.monotonic() + timeout_s
        with self._vehicle_seen:
            while True:
                for info in self.vehicles.values():
                    if system_id is None or info.system_id == system_id:
                        return info
                left = deadline - time.monotonic()
                if left <= 0:
                    raise NoVehicleError(
                        f"no vehicle heartbeat on {self.name} within {timeout_s:g} s" + self.signing_hint(-1)
                    )
                self._vehicle_seen.wait(left)

    def the_vehicle(self, timeout_s: float = 10.0, system_id: int | None = None) -> VehicleInfo:
        """The vehicle a command is for: the one with ``system_id``, or, without one, the only
        one on the link. Heartbeats come at 1 Hz, so after the first vehicle is heard the link
        listens ``VEHICLE_SETTLE_S`` more: with several, talking to whichever spoke first
        would command the wrong aircraft of a fleet, so they are named and none is chosen."""
        info = self.wait_vehicle(timeout_s, system_id)
        if system_id is not None:
            return info
        time.sleep(VEHICLE_SETTLE_S)
        with self._vehicle_seen:
            heard = sorted(self.vehicles.values(), key=lambda v: v.system_id)
        if len(heard) > 1:
            names = ", ".join(f"system {v.system_id} ({v.describe()})" for v in heard)
            raise InputError(f"{len(heard)} vehicles on {self.name}: {names}; pass --target-system N")
        return info

    def close(self) -> None:
        self._stop.set()
        self._reader.join(timeout=2.0)
        if self._heartbeat is not None:
            self._heartbeat.close()
        if self.forwarder is not None:
            self.forwarder.close()
        self._io.close()
        if self.tlog is not None:
            self.tlog.close()

    def __enter__(self) -> Link:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def pause_heartbeat(self, paused: bool = True) -> None:
        """Stop (or resume) the GCS heartbeat: how a test plays a GCS that went away."""
        if self._heartbeat is not None:
            self._heartbeat.pause(paused)

    def heartbeat_health(self) -> HeartbeatHealth | None:
        """How the GCS heartbeat is doing (None on a link that sends none: a replay)."""
        return self._heartbeat.health() if self._heartbeat is not None else None

    def _send_heartbeat(self) -> None:
        self.send(
            self.mav.heartbeat_encode(
                mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, mavlink.MAV_STATE_ACTIVE
            )
        )

    def _say_once(self, key: str, text: str) -> None:
        if key not in self._said:
            self._said.add(key)
            self.notify(text)

    def _read_loop(self) -> None:
        while not self._stop.is_set():
            try:
                msg = self._io.recv_msg()
            except Exception as exc:  # a reader that dies leaves the GCS deaf: count it, go on
                msg = None
                self.rx_faults += 1
                if not isinstance(exc, OSError | ValueError):
                    self._say_once(
                        f"rx {type(exc).__name__}", f"{self.name}: reading failed ({exc!r}); going on"
                    )
                self._stop.wait(0.05)
            if msg is None:
                self._io.select(0.05)
                continue
            try:
                self._dispatch(msg)
            except Exception as exc:
                self.rx_faults += 1
                self._say_once(f"dispatch {type(exc).__name__}", f"{self.name}: a message was lost ({exc!r})")

    def _dispatch(self, msg) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            self.rx_bad += 1
            if getattr(msg, "reason", "") == "Invalid signature":
                self.rx_bad_signature += 1
            return
        self.rx_messages += 1
        if self.tlog is not None or self.forwarder is not None:
            packet = bytes(msg.get_msgbuf())
            if self.tlog is not None:
                self.tlog.record(packet)
            if self.forwarder is not None:
                self.forwarder.from_vehicle(packet)
        if getattr(msg, "target_system", 0) not in (0, self.system_id):
            self.rx_for_others += 1
            return  # addressed to another ground station sharing the link: not ours
        if kind == "HEARTBEAT":
            self._note_heartbeat(msg)
        with self._subs_lock:
            subs = list(self._subs)
        for sub in subs:
            if sub.types is None or kind in sub.types:
                sub.put(msg)

    def ask(
        self, target: VehicleInfo, command: int, reply: str, wait_s: float, params: tuple = (), accept=None
    ):
        """Send COMMAND_LONG ``command`` (twice at most, its ACK not awaited) until a ``reply``
        message from ``target`` that ``accept`` takes arrives; the message, or None after
        ``wait_s``. For the requests whose answer is a message (HOME_POSITION,
        AUTOPILOT_VERSION), where the ACK says nothing."""
        p = [float(v) for v in params] + [0.0] * (7 - len(params))
        sub = self.subscribe({reply})
        try:
            for _ in range(2):
                self.send(self.mav.command_long_encode(target.system_id, target.component_id, command, 0, *p))
                deadline = time.monotonic() + wait_s / 2
                while (left := deadline - time.monotonic()) > 0:
                    msg = sub.get(left)
                    if (
                        msg is not None
                        and msg.get_srcSystem() == target.system_id
                        and (accept is None or accept(msg))
                    ):
                        return msg
            return None
        finally:
            self.unsubscribe(sub)

    def signing_hint(self, system_id: int) -> str:
        """Why a vehicle may not be answering, when signing explains it ('' otherwise)."""
        if system_id in self.signed_by and not self.has_key:
            return "; the vehicle signs its messages and this link has no key: pass --signing-key FILE"
        if self.has_key and self.rx_bad_signature and system_id not in self.vehicles:
            return (
                f"; {self.rx_bad_signature} messages failed this key's signature check: "
                "the vehicle has another key"
            )
        return ""

    def _note_heartbeat(self, msg) -> None:
        if msg.type == mavlink.MAV_TYPE_GCS or msg.autopilot == mavlink.MAV_AUTOPILOT_INVALID:
            self._note_other_station(msg)
            return
        sysid = msg.get_srcSystem()
        header = getattr(msg, "_header", None)
        if header is not None and getattr(header, "incompat_flags", 0) & mavlink.MAVLINK_IFLAG_SIGNED:
            self.signed_by.add(sysid)
            if not self.has_key:
                self._say_once(
                    f"unsigned {sysid}",
                    f"vehicle {sysid} signs its messages and this link has no key: it may refuse"
                    " every command on this port; pass --signing-key FILE",
                )
        self.last_heartbeat_s[sysid] = time.monotonic()
        if sysid not in self.vehicles:
            info = VehicleInfo(sysid, msg.get_srcComponent(), msg.autopilot, msg.type)
            with self._vehicle_seen:
                self.vehicles[sysid] = info
                self._vehicle_seen.notify_all()

    def _note_other_station(self, msg) -> None:
        """A ground station's heartbeat (heard on the link or from an ``--out`` peer): one
        with this link's own system id gets the vehicle's replies meant for either."""
        if msg.get_type() != "HEARTBEAT" or msg.type != mavlink.MAV_TYPE_GCS:
            return
        sysid, compid = msg.get_srcSystem(), msg.get_srcComponent()
        if sysid != self.system_id or (sysid, compid) in self.same_id_stations:
            return
        self.same_id_stations[(sysid, compid)] = mavlink.enums["MAV_TYPE"][msg.type].name
        self._say_once(
            f"same id {sysid}",
            f"another ground station (system {sysid}, component {compid}) uses this GCS's system id"
            f" {sysid} on {self.name}: the vehicle's replies go to both and transfers stall; give one"
            " of them its own id (vantage --source-system N, MAVProxy --source-system N)",
        )
