"""Mission, fence and rally upload, download and clear over the MAVLink mission protocol.

Built for lossy telemetry radios: every wait has a timeout that follows the measured
round trip (``gcs.rtt``; the spec's 1500 ms / 250 ms are the ceilings), every lost
packet is re-sent (after a timeout, go-back-N from the last requested item to one past
the last sent, so that a lost request costs no vehicle-side timeout either), and
out-of-sequence and stale replies are recognised and ignored. The retry budget is time,
not a count: a transfer fails only when nothing has moved for ``stall_timeout_s``
(30 s), so at 30 % loss a slow exchange finishes where five or twenty-five quick
retries would have given up; a failure still reports the retries and seconds it spent.

An upload succeeds only on the vehicle's final MISSION_ACK ACCEPTED followed, by
default, by a download that compares equal within the autopilot's storage rounding
(``gcs.conventions``). When every item was delivered but the final ACK itself is lost
(MAVSDK and PX4 do not repeat it; an ArduPilot answers a repeated last item with
MAV_MISSION_ERROR), the vehicle is asked: its item count, and if that matches, a
download, decide; the mission is uploaded again only if the vehicle does not hold it.
Nothing is reported successful that the vehicle does not hold. On failure or
cancellation the vehicle is told (MAV_MISSION_OPERATION_CANCELLED), so that it keeps its
previous mission.

ArduPilot keeps home at seq 0 of the flight plan: the mission's planned home (or the
vehicle's own, asked for with MAV_CMD_GET_HOME_POSITION) is sent there, and seq 0 is
never compared, because the vehicle returns its own home whatever it was sent. A vehicle
that refuses fences or rally points in the mission protocol (ArduPlane 4.0 answers
MAV_MISSION_UNSUPPORTED) gets them through the older FENCE_POINT / RALLY_POINT protocol
(``gcs.point_protocol``), chosen by that answer, as MAVProxy and Mission Planner do.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from gcs.command_frames import has_position
from gcs.conventions import Autopilot, Conventions
from gcs.firmware_support import firmware_version, unsupported_items
from gcs.link import Link, VehicleInfo
from gcs.mavlink import enum_description, enum_name, mavlink
from gcs.mission_wire import item_from_message, item_message
from gcs.point_protocol import PointClient
from gcs.rtt import RttEstimator
from gcs.transfer_errors import (
    TransferCancelled,
    TransferError,
    TransferRejected,
    TransferTimeout,
    UnsupportedItems,
    VerificationFailed,
)
from missions.items import Mission, MissionItem, deg_e7
from planning.errors import InputError

DEFAULT_TIMEOUT_S = 1.5
ITEM_TIMEOUT_S = 0.25
STALL_TIMEOUT_S = 30.0
# a download whose next item does not come for this long starts again from the list
# (MAVSDK's server abandons a transfer after a few re-requests of one item)
RESTART_AFTER_S = 5.0
FINAL_ACK_RETRIES = 10
MAX_UPLOAD_ATTEMPTS = 3  # whole uploads whose final ACK was lost and the vehicle lacks the mission
LOOKAHEAD_MAX = 8
HOME_WAIT_S = 1.0
# a vehicle none of whose heartbeats (1 Hz) arrived for this long is gone, not lossy:
# at 30 % loss ten in a row are lost once in 170,000 tries
SILENT_VEHICLE_S = 10.0
# MISSION_ACK carries no transaction id: an error ACK may be a late answer to a duplicate
# of an earlier packet. A rejection counts only if it comes at least half a round trip
# after our latest send (a reply cannot be faster) and only when it repeats.
REJECTIONS_TO_FAIL = 3


def _is_reply(est: RttEstimator, sent_at: float) -> bool:
    return time.monotonic() - sent_at >= 0.5 * (est.srtt_s or 0.0)


Progress = Callable[[str, int, int], None]  # (phase, done, total)


@dataclass
class TransferResult:
    """A completed transfer (failures raise ``TransferError`` instead)."""

    items: int
    seconds: float
    retries: int
    verified: bool = False
    final_ack_lost: bool = False
    attempts: int = 1
    rtt_ms: float | None = None
    opaque_id: int | None = None
    protocol: str = "mission"  # or the legacy "FENCE_POINT" / "RALLY_POINT"
    phases_s: dict[str, float] = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {
            "items": self.items,
            "seconds": round(self.seconds, 3),
            "retries": self.retries,
            "verified": self.verified,
            "final_ack_lost": self.final_ack_lost,
            "attempts": self.attempts,
            "rtt_ms": None if self.rtt_ms is None else round(self.rtt_ms, 1),
            "protocol": self.protocol,
        }


def conventions_for(vehicle: VehicleInfo, forced: str | None = None) -> Conventions:
    return Conventions.of(forced or vehicle.autopilot_name)


def _as_conventions(conventions: Conventions | str) -> Conventions:
    return conventions if isinstance(conventions, Conventions) else Conventions.of(conventions)


def _item_message(link: Link, target: VehicleInfo, seq: int, item: MissionItem, mission_type: int):
    return item_message(link.mav, target.system_id, target.component_id, seq, item, mission_type)


def home_item(home: tuple[float, float, float]) -> MissionItem:
    lat, lon, alt = home
    return MissionItem(
        mavlink.MAV_CMD_NAV_WAYPOINT, mavlink.MAV_FRAME_GLOBAL, x=deg_e7(lat), y=deg_e7(lon), z=float(alt)
    )


def wire_items(
    mission: Mission, conventions: Conventions | str, home: tuple[float, float, float] | None = None
) -> list[MissionItem]:
    """The items as sent: with ArduPilot's home at seq 0 of a flight plan (``home``, else the
    mission's planned home) and every DO_JUMP target moved one on to match; NaN params as 0
    for an autopilot that cannot take NaN (``Conventions.takes_nan``)."""
    conv = _as_conventions(conventions)
    items = list(mission.items) if conv.takes_nan else [_without_nan(i) for i in mission.items]
    if conv.home_at_seq0 and mission.type_name == "mission":
        items = [home_item(home or mission.planned_home), *_shift_jumps(items, +1)]
    return items


def _without_nan(item: MissionItem) -> MissionItem:
    p = [0.0 if math.isnan(v) else v for v in item.params()]
    z = 0.0 if math.isnan(item.z) else item.z
    if p == list(item.params()) and z == item.z:
        return item
    return replace(item, param1=p[0], param2=p[1], param3=p[2], param4=p[3], z=z)


def _shift_jumps(items: list[MissionItem], offset: int) -> list[MissionItem]:
    out = []
    for it in items:
        if it.command == mavlink.MAV_CMD_DO_JUMP:
            it = replace(it, param1=it.param1 + offset)
        out.append(it)
    return out


def _close(a: float, b: float, tol: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return (math.isnan(a) and math.isnan(b)) or (tol > 0 and (a == 0 or b == 0))
    return abs(a - b) <= tol + 1e-6 * abs(a)


def same_items(
    sent: list[MissionItem],
    got: list[MissionItem],
    conventions: Conventions | str,
    mission_type: int = mavlink.MAV_MISSION_TYPE_MISSION,
    sent_word: str = "sent",
) -> str | None:
    """None if the vehicle holds what was sent (within its rounding), else what differs.
    ``sent_word``: what ``sent`` is, in the answer ("planned", for a plan never uploaded).

    On an autopilot that keeps its home at seq 0 of the flight plan, seq 0 is not compared:
    the vehicle returns its own home there whatever it was sent. Nor is the frame of a
    command that has no position (``gcs.command_frames``)."""
    conv = _as_conventions(conventions)
    if len(sent) != len(got):
        return f"vehicle holds {len(got)} items, {len(sent)} were {sent_word}"
    rounding = conv.stores_rounded
    skip_home = conv.home_at_seq0 and mission_type == mavlink.MAV_MISSION_TYPE_MISSION
    for seq, (a, b) in enumerate(zip(sent, got, strict=True)):
        if seq == 0 and skip_home:
            continue
        if a.command != b.command:
            return f"item {seq}: command {a.name} {sent_word}, {b.name} stored"
        # a command without a position (RTL, DO_, CONDITION_) has a frame the vehicle
        # ignores and stores as it likes (gcs.command_frames): not a difference
        frame_differs = a.frame != b.frame and has_position(a.command)
        if frame_differs and not (rounding and a.frame == mavlink.MAV_FRAME_MISSION):
            return f"item {seq}: frame {a.frame} {sent_word}, {b.frame} stored"
        if (a.x, a.y) != (b.x, b.y) and (a.is_global or not rounding):
            return f"item {seq}: position ({a.x}, {a.y}) {sent_word}, ({b.x}, {b.y}) stored"
        if not _close(a.z, b.z, conv.z_tolerance_m()) and not conv.drops_z(a.command):
            return f"item {seq}: z {a.z} {sent_word}, {b.z} stored"
        for k, (pa, pb) in enumerate(zip(a.params(), b.params(), strict=True), 1):
            if not _close(pa, pb, conv.param_tolerance(pa)):
                return f"item {seq}: param{k} {pa} {sent_word}, {pb} stored"
    return None


class MissionClient:
    """Mission protocol client for one vehicle on a ``Link``."""

    def __init__(
        self,
        link: Link,
        target: VehicleInfo,
        conventions: str | None = None,
        stall_timeout_s: float = STALL_TIMEOUT_S,
    ) -> None:
        self.link = link
        self.target = target
        self.conv = conventions_for(target, conventions)
        self.stall_timeout_s = stall_timeout_s
        self.restart_after_s = RESTART_AFTER_S
        # one estimate of the link serves every exchange; the spec's values are where an
        # unmeasured exchange starts and what no timeout exceeds
        self.rtt = RttEstimator(ITEM_TIMEOUT_S, DEFAULT_TIMEOUT_S)
        self._lock = threading.Lock()
        self._retries = 0  # re-sends of the operation in progress
        # mission types this vehicle takes only as FENCE_POINT / RALLY_POINT
        self._legacy: set[int] = set()
        self.firmware: tuple[int, int, int] | None = None  # the autopilot's release, once asked

    @property
    def conventions(self) -> Autopilot:
        return self.conv.autopilot

    # --- filtering ----------------------------------------------------------------------
    def _ours(self, msg, mission_type: int) -> bool:
        if msg.get_srcSystem() != self.target.system_id:
            return False
        if getattr(msg, "target_system", 0) not in (0, self.link.mav.srcSystem):
            return False
        return getattr(msg, "mission_type", mission_type) == mission_type

    def _cancel_on_vehicle(self, mission_type: int) -> None:
        self.link.send(
            self.link.mav.mission_ack_encode(
                self.target.system_id,
                self.target.component_id,
                mavlink.MAV_MISSION_OPERATION_CANCELLED,
                mission_type,
            )
        )

    def _run(self, op: Callable[[], TransferResult | Mission]):
        """Run one public operation: serialised, its retries counted, a failure stamped with
        the retries and seconds it spent."""
        with self._lock:
            self._retries = 0
            started = time.monotonic()
            try:
                return op()
            except TransferError as exc:
                exc.retries, exc.seconds = self._retries, time.monotonic() - started
                raise

    # --- upload -------------------------------------------------------------------------
    def upload(
        self,
        mission: Mission,
        *,
        verify: bool = True,
        progress: Progress | None = None,
        cancel: threading.Event | None = None,
        allow_empty: bool = False,
    ) -> TransferResult:
        """Upload ``mission`` (replacing the vehicle's one of the same type); raises on failure.
        An empty one would clear the vehicle's: refused (``InputError``) unless ``allow_empty``
        (the CLI's ``--allow-empty``); ``clear()`` says so outright."""
        if not len(mission.items) and not allow_empty:
            raise InputError(
                f"an empty {mission.type_name} would clear the vehicle's {mission.type_name}: nothing was"
                " sent (pass allow_empty=True, or call clear(), to clear it on purpose)"
            )
        return self._run(lambda: self._upload(mission, verify, progress, cancel))

    def _upload(self, mission: Mission, verify: bool, progress, cancel) -> TransferResult:
        if mission.mission_type in self._legacy:
            return self._upload_legacy(mission, verify, progress, cancel)
        self.check_supported(mission)
        started = time.monotonic()
        home = None
        if self.conv.home_at_seq0 and mission.type_name == "mission" and mission.home is None:
            home = self.vehicle_home()
        items = wire_items(mission, self.conv, home)
        phases: dict[str, float] = {}
        attempts, final_ack_lost, verified, opaque = 0, False, False, None
        while True:
            attempts += 1
            t0 = time.monotonic()
            try:
                accepted, opaque = self._upload_once(items, mission.mission_type, progress, cancel)
            except TransferRejected as exc:
                if exc.result == mavlink.MAV_MISSION_UNSUPPORTED and mission.type_name != "mission":
                    self._legacy.add(mission.mission_type)
                    return self._upload_legacy(mission, verify, progress, cancel)
                raise
            phases["upload"] = phases.get("upload", 0.0) + time.monotonic() - t0
            final_ack_lost = final_ack_lost or not accepted
            if accepted and not verify:
                break
            t0 = time.monotonic()
            self._settle()
            if not accepted and self._count_on_vehicle(mission.mission_type, cancel) != len(items):
                phases["settle"] = phases.get("settle", 0.0) + time.monotonic() - t0
                if attempts >= MAX_UPLOAD_ATTEMPTS:
                    raise TransferTimeout(
                        f"upload of {len(mission)} items: {attempts} uploads ended without the "
                        "vehicle's final acknowledgement, and it does not hold the mission"
                    )
                continue  # the vehicle did not take it: upload again
            got = self._download_items(mission.mission_type, progress, cancel)
            phases["verify"] = phases.get("verify", 0.0) + time.monotonic() - t0
            diff = same_items(items, got, self.conv, mission.mission_type)
            if diff is None:
                verified = verify
                break
            if accepted:
                raise VerificationFailed(f"upload verification failed: {diff}")
        return TransferResult(
            len(mission),
            time.monotonic() - started,
            self._retries,
            verified=verified,
            final_ack_lost=final_ack_lost,
            attempts=attempts,
            rtt_ms=self._rtt_ms(),
            opaque_id=opaque,
            phases_s=phases,
        )

    def check_supported(self, mission: Mission) -> None:
        """Raise ``UnsupportedItems`` if this vehicle's release cannot take (or fly) items of
        ``mission``; call it for every part of a multi-part upload before sending any."""
        if mission.type_name != "mission" or self.conv.autopilot is not Autopilot.ARDUPILOT:
            return
        if self.firmware is None:
            self.firmware = firmware_version(self.link, self.target)
        plane = self.target.mav_type == mavlink.MAV_TYPE_FIXED_WING
        refused = unsupported_items(mission, self.conv.autopilot, self.firmware, plane)
        if refused:
            raise UnsupportedItems(
                "the vehicle would refuse this mission; nothing was sent: " + "; ".join(refused)
            )

    def vehicle_home(self) -> tuple[float, float, float] | None:
        """The vehicle's home (lat, lon, alt AMSL), asked for with MAV_CMD_GET_HOME_POSITION;
        None if it has none or does not answer within a second."""
        msg = self.link.ask(self.target, mavlink.MAV_CMD_GET_HOME_POSITION, "HOME_POSITION", HOME_WAIT_S)
        if msg is None or (msg.latitude == 0 and msg.longitude == 0):
            return None
        return (msg.latitude / 1e7, msg.longitude / 1e7, msg.altitude / 1000)

    def _settle(self) -> None:
        """Let the answers to our last re-sends drain before the next exchange: an ArduPilot
        answers every item that arrives after it finished with MAV_MISSION_ERROR."""
        srtt = self.rtt.srtt_s or ITEM_TIMEOUT_S
        time.sleep(min(2 * srtt + 4 * self.rtt.rttvar_s, 0.5))

    def _rtt_ms(self) -> float | None:
        return None if self.rtt.srtt_s is None else self.rtt.srtt_s * 1000

    def _timeout(self, opening: bool) -> float:
        """Unmeasured, every exchange starts at the item timeout (0.25 s) and backs off; an
        opening exchange (COUNT, REQUEST_LIST, CLEAR_ALL) may grow to the spec's 1.5 s, so a
        vehicle slow to prepare its storage is still waited for. Re-sending an opening
        request early is harmless: it restarts a transfer that has not begun."""
        return self.rtt.timeout_for(ITEM_TIMEOUT_S, DEFAULT_TIMEOUT_S if opening else ITEM_TIMEOUT_S)

    def _check_going_on(self, cancel, mission_type: int, what: str) -> None:
        if cancel is not None and cancel.is_set():
            self._cancel_on_vehicle(mission_type)
            raise TransferCancelled(f"{what} cancelled by the operator; the vehicle keeps its mission")
        heard = self.link.last_heartbeat_s.get(self.target.system_id)
        if heard is not None and time.monotonic() - heard > SILENT_VEHICLE_S:
            raise TransferTimeout(
                f"{what} abandoned: no heartbeat from vehicle {self.target.system_id} for "
                f"{time.monotonic() - heard:.0f} s (the link is lost or the vehicle is gone)"
            )

    def _upload_once(self, items, mission_type, progress, cancel) -> tuple[bool, int | None]:
        """One MISSION_COUNT ... MISSION_ACK exchange: (True, opaque id) if ACCEPTED arrived;
        (False, None) if every item went out but the final ACK did not come back.

        Long because it is one state machine over one subscription: what was requested,
        what went out, when, how often; split, its state would travel in a bag."""
        link, tgt, n = self.link, self.target, len(items)
        sub = link.subscribe({"MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"})
        try:
            count_msg = link.mav.mission_count_encode(tgt.system_id, tgt.component_id, n, mission_type)
            link.send(count_msg)
            # what went out last (-1: MISSION_COUNT), when it first went, how often
            last_seq, last_msg, last_sent_at, sends_of_last = -1, count_msg, time.monotonic(), 1
            last_any_send_at = progress_at = last_sent_at
            highest = -1  # highest seq the vehicle has requested
            sent_through = -1  # highest seq sent (a look-ahead may run one past ``highest``)
            final_retries = rejections = 0
            while True:
                self._check_going_on(cancel, mission_type, "upload")
                est = self.rtt
                timeout_s = self._timeout(opening=highest < 0)
                # timed from the last send, not from the last message: another vehicle's or
                # GCS's traffic on the link must not put off a re-send
                wait_s = timeout_s - (time.monotonic() - last_any_send_at)
                msg = sub.get(wait_s) if wait_s > 0 else None
                if msg is None:
                    if sent_through == n - 1:
                        final_retries += 1
                        if final_retries > FINAL_ACK_RETRIES:
                            return False, None
                    if time.monotonic() - progress_at > self.stall_timeout_s:
                        self._cancel_on_vehicle(mission_type)
                        where = "MISSION_COUNT" if highest < 0 else f"item {highest}"
                        raise TransferTimeout(
                            f"upload timed out: no reply to {where} for {self.stall_timeout_s:g} s "
                            f"({self._retries} retries)" + self.link.signing_hint(self.target.system_id)
                        )
                    self._retries += 1
                    est.on_timeout()
                    if highest < 0:
                        link.send(last_msg)  # MISSION_COUNT again
                    else:
                        # go-back-N: the vehicle holds at least every item before ``highest`` and
                        # at most everything sent; re-send that span plus the next item, in order.
                        # It takes the one it expects and drops the rest, so each timeout makes
                        # progress whichever way the loss went (and no duplicate starves a vehicle
                        # whose re-request timer restarts on every item, as MAVSDK's does)
                        stop = min(sent_through + 1, highest + LOOKAHEAD_MAX, n - 1)
                        for k in range(highest, stop + 1):
                            link.send(_item_message(link, tgt, k, items[k], mission_type))
                        sent_through = max(sent_through, stop)
                    last_any_send_at = time.monotonic()
                    sends_of_last += 1
                    continue
                if not self._ours(msg, mission_type):
                    continue
                if msg.get_type() == "MISSION_ACK":
                    result = msg.type
                    if result == mavlink.MAV_MISSION_ACCEPTED:
                        if sent_through == n - 1 or n == 0:
                            return True, getattr(msg, "opaque_id", None)
                        continue  # a stale ACK of an earlier transfer
                    if result == mavlink.MAV_MISSION_INVALID_SEQUENCE:
                        continue  # out-of-sequence is recoverable (spec); ArduPilot sends it often
                    if sent_through == n - 1 and sends_of_last > 1 and result == mavlink.MAV_MISSION_ERROR:
                        # the vehicle had finished and now refuses our repeat of the last item
                        return False, None
                    if not _is_reply(est, last_any_send_at):
                        continue
                    rejections += 1
                    if rejections >= REJECTIONS_TO_FAIL or result == mavlink.MAV_MISSION_UNSUPPORTED:
                        self._cancel_on_vehicle(mission_type)
                        where = (
                            "MISSION_COUNT"
                            if highest < 0
                            else self._item_name(items, max(highest, 0), mission_type)
                        )
                        raise TransferRejected(
                            f"vehicle rejected the upload at {where}: "
                            f"{enum_description('MAV_MISSION_RESULT', result)}",
                            result,
                        )
                    link.send(last_msg)
                    last_any_send_at = time.monotonic()
                    sends_of_last += 1
                    continue
                seq = msg.seq
                if seq >= n or seq < highest:
                    continue  # stale, reordered or duplicated request
                now = time.monotonic()
                if seq == highest + 1 and sends_of_last == 1:
                    # Karn's rule: time only exchanges whose request went out once
                    self.rtt.sample(now - last_sent_at)
                if seq > highest:
                    highest, progress_at = seq, now
                    est.backoff = 1.0  # progress shows the link works; losses are noise
                    if progress is not None:
                        progress("upload", seq, n)
                if seq == last_seq and not _is_reply(est, last_any_send_at):
                    # a duplicate of a request we just answered: answering it too would
                    # double the traffic at every duplication, a storm over a long upload
                    continue
                last_msg = _item_message(link, tgt, seq, items[seq], mission_type)
                link.send(last_msg)
                last_any_send_at = now
                sent_through = max(sent_through, seq)
                if seq == last_seq:
                    sends_of_last += 1
                else:
                    last_seq, last_sent_at, sends_of_last = seq, now, 1
        finally:
            link.unsubscribe(sub)

    def _item_name(self, items: list[MissionItem], seq: int, mission_type: int) -> str:
        """``seq`` on the wire as the operator's file numbers it (ArduPilot's home is seq 0)."""
        shift = int(self.conv.home_at_seq0 and mission_type == mavlink.MAV_MISSION_TYPE_MISSION)
        if shift and seq == 0:
            return "seq 0 (home)"
        return f"item {seq - shift} ({items[seq].name})"

    def _upload_legacy(self, mission: Mission, verify: bool, progress, cancel) -> TransferResult:
        started = time.monotonic()
        client = PointClient(self.link, self.target, mission.mission_type, self.stall_timeout_s)
        try:
            verified = client.upload(mission, verify=verify, progress=progress, cancel=cancel)
        finally:
            self._retries += client.retries
        return TransferResult(
            len(mission),
            time.monotonic() - started,
            self._retries,
            verified=verified,
            protocol=client.protocol_name,
        )

    # --- download -----------------------------------------------------------------------
    def download(
        self,
        mission_type: int = mavlink.MAV_MISSION_TYPE_MISSION,
        *,
        progress: Progress | None = None,
        cancel: threading.Event | None = None,
    ) -> Mission:
        return self._run(lambda: self._download(mission_type, progress, cancel))

    def _download(self, mission_type: int, progress, cancel) -> Mission:
        if mission_type in self._legacy:
            client = PointClient(self.link, self.target, mission_type, self.stall_timeout_s)
            return client.download(progress=progress, cancel=cancel)
        items = self._download_items(mission_type, progress, cancel)
        if self.conv.home_at_seq0 and mission_type == mavlink.MAV_MISSION_TYPE_MISSION and items:
            home = items[0]
            return Mission(
                tuple(_shift_jumps(items[1:], -1)), mission_type, home=(home.lat_deg, home.lon_deg, home.z)
            )
        return Mission(tuple(items), mission_type)

    def _exchange(
        self,
        sub,
        request,
        accept: Callable,
        opening: bool,
        what: str,
        mission_type: int,
        cancel,
        give_up_s: float | None = None,
    ):
        """Send ``request`` until a message ``accept`` takes arrives, re-sending after each
        timeout; ``TransferTimeout`` after ``give_up_s`` (the stall timeout) without it.
        A refusal counts as the vehicle's answer only when it could be a reply to what was
        sent and comes ``REJECTIONS_TO_FAIL`` times, the request sent again after each, as
        in an upload: ArduPilot answers an upload's late repeat of its last item with
        MAV_MISSION_ERROR, which can arrive while the verifying download opens (a fresh
        CI run's demo failed "vehicle refused MISSION_COUNT" on it, through 2 % loss)."""
        est = self.rtt
        give_up_s = self.stall_timeout_s if give_up_s is None else give_up_s
        self.link.send(request)
        sent_at = last_send_at = time.monotonic()
        sends, rejections = 1, 0
        while True:
            self._check_going_on(cancel, mission_type, "transfer")
            # timed from the last send: a stream of messages not for this exchange (another
            # vehicle's, another GCS's) had put off every re-send until the stall timeout
            wait_s = self._timeout(opening) - (time.monotonic() - last_send_at)
            msg = sub.get(wait_s) if wait_s > 0 else None
            if msg is None:
                if time.monotonic() - sent_at > give_up_s:
                    raise TransferTimeout(
                        f"timed out waiting for {what} for {give_up_s:g} s ({self._retries} retries)"
                        + self.link.signing_hint(self.target.system_id)
                    )
                self._retries += 1
                est.on_timeout()
                self.link.send(request)
                last_send_at = time.monotonic()
                sends += 1
                continue
            if not self._ours(msg, mission_type):
                continue
            if msg.get_type() == "MISSION_ACK" and not accept(msg):
                if msg.type in (mavlink.MAV_MISSION_ACCEPTED, mavlink.MAV_MISSION_INVALID_SEQUENCE):
                    continue
                if not _is_reply(est, last_send_at):
                    continue
                rejections += 1
                if rejections < REJECTIONS_TO_FAIL and msg.type != mavlink.MAV_MISSION_UNSUPPORTED:
                    self.link.send(request)
                    last_send_at = time.monotonic()
                    sends += 1
                    continue
                raise TransferRejected(
                    f"vehicle refused {what}: {enum_description('MAV_MISSION_RESULT', msg.type)}", msg.type
                )
            if accept(msg):
                if sends == 1:
                    est.sample(time.monotonic() - sent_at)
                return msg

    def _request_count(self, sub, mission_type: int, cancel, give_up_s: float | None = None) -> int:
        """MISSION_REQUEST_LIST until the vehicle's MISSION_COUNT: how many items it holds."""
        tgt = self.target
        req = self.link.mav.mission_request_list_encode(tgt.system_id, tgt.component_id, mission_type)
        is_count = lambda m: m.get_type() == "MISSION_COUNT"  # noqa: E731
        return int(
            self._exchange(sub, req, is_count, True, "MISSION_COUNT", mission_type, cancel, give_up_s).count
        )

    def _count_on_vehicle(self, mission_type: int, cancel) -> int:
        """How many items of ``mission_type`` the vehicle holds (a MISSION_COUNT, no download)."""
        link = self.link
        sub = link.subscribe({"MISSION_COUNT", "MISSION_ACK"})
        try:
            count = self._request_count(sub, mission_type, cancel)
            # a count opens a download on the vehicle; end it at once
            self._cancel_on_vehicle(mission_type)
            return count
        finally:
            link.unsubscribe(sub)

    def _download_items(self, mission_type, progress, cancel) -> list[MissionItem]:
        """All items of ``mission_type``. A download that stalls for ``restart_after_s`` (the
        vehicle abandoned the transfer: MAVSDK's server does after a few re-requests of one
        item) restarts from MISSION_REQUEST_LIST and item 0, as the spec's in-order requests
        require, until nothing new has arrived for ``stall_timeout_s``."""
        best, progress_at = 0, time.monotonic()
        while True:
            got: dict[int, MissionItem] = {}
            try:
                n = self._download_pass(mission_type, got, progress, cancel)
                return [got[k] for k in range(n)]
            except TransferTimeout:
                now = time.monotonic()
                if len(got) > best:
                    best, progress_at = len(got), now
                if now - progress_at > self.stall_timeout_s:
                    raise

    def _download_pass(self, mission_type, got: dict[int, MissionItem], progress, cancel) -> int:
        link, tgt = self.link, self.target
        sub = link.subscribe({"MISSION_COUNT", "MISSION_ITEM_INT", "MISSION_ITEM", "MISSION_ACK"})
        give_up = min(self.restart_after_s, self.stall_timeout_s)
        try:
            n = self._request_count(sub, mission_type, cancel, give_up)
            for seq in range(n):
                req = link.mav.mission_request_int_encode(tgt.system_id, tgt.component_id, seq, mission_type)
                msg = self._exchange(
                    sub,
                    req,
                    lambda m, s=seq: m.get_type() in ("MISSION_ITEM_INT", "MISSION_ITEM") and m.seq == s,
                    False,
                    f"item {seq}",
                    mission_type,
                    cancel,
                    give_up,
                )
                got[seq] = item_from_message(msg)
                if progress is not None:
                    progress("download", seq + 1, n)
            link.send(
                link.mav.mission_ack_encode(
                    tgt.system_id, tgt.component_id, mavlink.MAV_MISSION_ACCEPTED, mission_type
                )
            )
            return n
        finally:
            link.unsubscribe(sub)

    # --- clear --------------------------------------------------------------------------
    def clear(self, mission_type: int = mavlink.MAV_MISSION_TYPE_MISSION) -> TransferResult:
        return self._run(lambda: self._clear(mission_type))

    def _clear(self, mission_type: int) -> TransferResult:
        started = time.monotonic()
        if mission_type in self._legacy:
            PointClient(self.link, self.target, mission_type, self.stall_timeout_s).clear()
            return TransferResult(0, time.monotonic() - started, self._retries)
        sub = self.link.subscribe({"MISSION_ACK"})
        try:
            req = self.link.mav.mission_clear_all_encode(
                self.target.system_id, self.target.component_id, mission_type
            )
            ack = self._exchange(
                sub, req, lambda m: True, True, "the clear's MISSION_ACK", mission_type, None
            )
            if ack.type != mavlink.MAV_MISSION_ACCEPTED:
                raise TransferRejected(
                    f"vehicle refused to clear: {enum_name('MAV_MISSION_RESULT', ack.type)}", ack.type
                )
            return TransferResult(0, time.monotonic() - started, self._retries)
        finally:
            self.link.unsubscribe(sub)
