"""A MAVLink connection the rest of the GCS shares: connection strings, heartbeat, routing.

``Link`` owns one pymavlink connection, a reader thread that hands every message to the
subscribers that asked for its type, and a 1 Hz GCS heartbeat (vehicles and MAVSDK
drop a GCS that stops sending it). Connection strings are the ones mavutil and MAVProxy
users know: ``udpin:HOST:PORT``, ``udpout:HOST:PORT``, ``tcp:HOST:PORT``,
``tcpin:HOST:PORT``, ``/dev/ttyUSB0,57600``.
"""

from __future__ import annotations

import contextlib
import queue
import threading
import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from gcs.conventions import Autopilot
from gcs.forwarding import Forwarder
from gcs.mavlink import GCS_COMPONENT_ID, GCS_SYSTEM_ID, mavlink, mavutil
from gcs.tlog import TlogWriter
from planning.errors import ExitCode, InputError, VantageError

VEHICLE_SETTLE_S = 1.1  # one heartbeat period and a little: long enough to hear every vehicle
URL_SCHEMES = ("udpin:", "udpout:", "udp:", "tcp:", "tcpin:", "serial:")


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


def open_connection(url: str, system_id: int = GCS_SYSTEM_ID, component_id: int = GCS_COMPONENT_ID):
    """A pymavlink connection for ``url``; a clear error for a malformed one."""
    device, baud = url, 57600
    if url.startswith("serial:"):
        device = url[len("serial:") :]
    if not url.startswith(URL_SCHEMES[:-1]):
        if "," in device:
            device, baud_text = device.rsplit(",", 1)
            try:
                baud = int(baud_text)
            except ValueError:
                raise InputError(f"connection {url!r}: baud rate {baud_text!r} is not a number") from None
        if not device.startswith("/") and not device.upper().startswith("COM"):
            raise InputError(
                f"connection {url!r} not understood; use udpin:HOST:PORT, udpout:HOST:PORT, "
                "tcp:HOST:PORT, tcpin:HOST:PORT or a serial device such as /dev/ttyUSB0,57600"
            )
    else:
        hostport = url.split(":", 1)[1]
        host, _, port = hostport.rpartition(":")
        if not host or not port.isdigit():
            raise InputError(f"connection {url!r}: expected HOST:PORT after the scheme")
        if not 0 < int(port) <= 65535:
            raise InputError(f"connection {url!r}: port {port} is not within 1..65535")
    try:
        return mavutil.mavlink_connection(
            device, baud=baud, source_system=system_id, source_component=component_id, autoreconnect=True
        )
    except (OSError, ValueError) as exc:
        raise InputError(f"connection {url!r} could not be opened: {exc}") from None
    except ImportError as exc:  # pymavlink imports pyserial only for a serial device
        raise InputError(f"connection {url!r}: serial links need pyserial ({exc})") from None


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
    ) -> None:
        """``forward_to``: pymavlink connections of other ground stations (``gcs.forwarding``)."""
        self.conn = conn
        self.tlog = tlog  # every packet in and out, as a .tlog (gcs.tlog)
        self.forwarder = Forwarder(forward_to, self.write_raw) if forward_to else None
        self.name = name or getattr(conn, "address", "")
        self._send_lock = threading.Lock()
        self._subs_lock = threading.Lock()
        self._subs: list[Subscription] = []
        self._stop = threading.Event()
        self._heartbeat_paused = threading.Event()
        self.vehicles: dict[int, VehicleInfo] = {}
        self._vehicle_seen = threading.Condition()
        self.rx_messages = 0
        self.rx_bad = 0
        self.rx_bad_signature = 0  # messages a key of ours refused
        self.rx_for_others = 0  # addressed to another system (a GCS we forward for): not dispatched
        self.signed_by: set[int] = set()  # systems whose messages carry a signature
        self.last_heartbeat_s: dict[int, float] = {}
        self._reader = threading.Thread(target=self._read_loop, name=f"mavlink-rx {self.name}", daemon=True)
        self._heartbeat = None
        if heartbeat_hz > 0:
            self._heartbeat_period_s = 1.0 / heartbeat_hz
            self._heartbeat = threading.Thread(target=self._heartbeat_loop, name="gcs-heartbeat", daemon=True)
        self._reader.start()
        if self._heartbeat is not None:
            self._heartbeat.start()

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
        forward_urls: Iterable[str] = (),
    ) -> Link:
        """``tlog_path``: record the session there (``gcs.tlog``); ``forward_urls``: other
        ground stations that share the link (``gcs.forwarding``, MAVProxy's ``--out``)."""
        tlog = TlogWriter(tlog_path) if tlog_path is not None else None
        opened = []
        try:
            conn = open_connection(url, system_id, component_id)
            opened.append(conn)
            outs = [open_connection(u, system_id, component_id) for u in forward_urls]
        except BaseException:
            for c in opened:
                with contextlib.suppress(Exception):
                    c.close()
            if tlog is not None:
                tlog.close()
            raise
        if signing_key is not None:
            conn.setup_signing(signing_key, sign_outgoing=True)
        return cls(conn, heartbeat_hz=heartbeat_hz, name=url, tlog=tlog, forward_to=outs)

    @property
    def mav(self):
        """The pymavlink encoder (``link.mav.mission_count_encode(...)``)."""
        return self.conn.mav

    def send(self, msg) -> None:
        with self._send_lock:
            self.conn.mav.send(msg)
            if self.tlog is not None:
                self.tlog.record(msg.get_msgbuf())

    def write_raw(self, packet: bytes) -> None:
        """A packet another ground station sent, to the vehicle as it is (``gcs.forwarding``)."""
        with self._send_lock:
            with contextlib.suppress(OSError):
                self.conn.write(packet)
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
            self._heartbeat.join(timeout=2.0)
        if self.forwarder is not None:
            self.forwarder.close()
        with contextlib.suppress(Exception):
            self.conn.close()
        if self.tlog is not None:
            self.tlog.close()

    def __enter__(self) -> Link:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def pause_heartbeat(self, paused: bool = True) -> None:
        """Stop (or resume) the GCS heartbeat: how a test plays a GCS that went away."""
        if paused:
            self._heartbeat_paused.set()
        else:
            self._heartbeat_paused.clear()

    def _heartbeat_loop(self) -> None:
        while not self._stop.is_set():
            if self._heartbeat_paused.is_set():
                self._stop.wait(self._heartbeat_period_s)
                continue
            with contextlib.suppress(OSError):
                self.send(
                    self.mav.heartbeat_encode(
                        mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, mavlink.MAV_STATE_ACTIVE
                    )
                )
            self._stop.wait(self._heartbeat_period_s)

    def _read_loop(self) -> None:
        while not self._stop.is_set():
            try:
                msg = self.conn.recv_msg()
            except (OSError, ValueError):
                msg = None
                self._stop.wait(0.05)
            if msg is None:
                self.conn.select(0.05)
                continue
            kind = msg.get_type()
            if kind == "BAD_DATA":
                self.rx_bad += 1
                if getattr(msg, "reason", "") == "Invalid signature":
                    self.rx_bad_signature += 1
                continue
            self.rx_messages += 1
            if self.tlog is not None:
                self.tlog.record(msg.get_msgbuf())
            if self.forwarder is not None:
                self.forwarder.from_vehicle(bytes(msg.get_msgbuf()))
            if getattr(msg, "target_system", 0) not in (0, self.conn.mav.srcSystem):
                self.rx_for_others += 1
                continue  # addressed to another ground station sharing the link: not ours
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
        has_key = getattr(self.conn.mav, "signing", None) is not None and self.conn.mav.signing.secret_key
        if system_id in self.signed_by and not has_key:
            return "; the vehicle signs its messages and this link has no key: pass --signing-key FILE"
        if has_key and self.rx_bad_signature and system_id not in self.vehicles:
            return (
                f"; {self.rx_bad_signature} messages failed this key's signature check: "
                "the vehicle has another key"
            )
        return ""

    def _note_heartbeat(self, msg) -> None:
        if msg.type == mavlink.MAV_TYPE_GCS or msg.autopilot == mavlink.MAV_AUTOPILOT_INVALID:
            return
        sysid = msg.get_srcSystem()
        header = getattr(msg, "_header", None)
        if header is not None and getattr(header, "incompat_flags", 0) & mavlink.MAVLINK_IFLAG_SIGNED:
            self.signed_by.add(sysid)
        self.last_heartbeat_s[sysid] = time.monotonic()
        if sysid not in self.vehicles:
            info = VehicleInfo(sysid, msg.get_srcComponent(), msg.autopilot, msg.type)
            with self._vehicle_seen:
                self.vehicles[sysid] = info
                self._vehicle_seen.notify_all()
