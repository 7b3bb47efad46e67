"""Mission, fence and rally upload, download and clear over the MAVLink mission protocol.

Built for lossy telemetry radios: every wait has a timeout that follows the measured
round trip (``gcs.rtt``; the spec's 1500 ms / 250 ms are the ceilings), every lost
packet is re-sent (after a timeout, go-back-N from the last requested item to one past
the last sent, so that a lost request costs no vehicle-side timeout either),
out-of-sequence and stale replies are recognised and ignored, and
the retry count is bounded per step (25, not the spec's 5: at 30 % loss each way five
retries lose about 2 % of steps, which ends almost every 1000-item upload).

An upload succeeds only on the vehicle's final MISSION_ACK ACCEPTED followed, by
default, by a download that compares equal within the autopilot's storage rounding.
One case is handled differently on purpose: when every item was delivered but the final
ACK itself is lost (MAVSDK and PX4 do not repeat it), the download decides; without
verification the whole upload is repeated. Nothing is reported successful that the
vehicle does not hold. On failure or cancellation the vehicle is told
(MAV_MISSION_OPERATION_CANCELLED), so that it keeps its previous mission.

Conventions: ArduPilot keeps home at seq 0 of the mission (an item is sent there and
stripped on download) and stores values rounded; PX4 and others store items as sent.
They are picked from the HEARTBEAT's autopilot field unless forced.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from gcs.link import Link, VehicleInfo
from gcs.mavlink import enum_description, enum_name, mavlink
from gcs.mission_wire import item_from_message, item_message
from gcs.rtt import RttEstimator
from missions.items import Mission, MissionItem, deg_e7
from planning.errors import VantageError

MAX_RETRIES_PER_STEP = 25
DEFAULT_TIMEOUT_S = 1.5
ITEM_TIMEOUT_S = 0.25
MAX_UPLOAD_ATTEMPTS = 3
FINAL_ACK_RETRIES = 10
LOOKAHEAD_MAX = 8
# MISSION_ACK carries no transaction id: an error ACK may be a late answer to a duplicate
# of an earlier packet. A rejection counts only if it comes at least half a round trip
# after our latest send (a reply cannot be faster) and only when it repeats.
REJECTIONS_TO_FAIL = 3


def _is_reply(est: RttEstimator, sent_at: float) -> bool:
    return time.monotonic() - sent_at >= 0.5 * (est.srtt_s or 0.0)


Progress = Callable[[str, int, int], None]  # (phase, done, total)

_FRAME_NORMAL = {
    mavlink.MAV_FRAME_GLOBAL_INT: mavlink.MAV_FRAME_GLOBAL,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT: mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT,
}


class TransferError(VantageError):
    exit_code = 5


class TransferTimeout(TransferError):
    exit_code = 5


class TransferRejected(TransferError):
    exit_code = 6


class VerificationFailed(TransferError):
    exit_code = 7


class TransferCancelled(TransferError):
    exit_code = 130


@dataclass
class TransferResult:
    ok: bool
    items: int
    seconds: float
    retries: int
    error: str | None = None
    verified: bool = False
    final_ack_lost: bool = False
    attempts: int = 1
    rtt_ms: float | None = None
    opaque_id: int | None = None
    phases_s: dict[str, float] = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {
            "ok": self.ok,
            "items": self.items,
            "seconds": round(self.seconds, 3),
            "retries": self.retries,
            "error": self.error,
            "verified": self.verified,
            "final_ack_lost": self.final_ack_lost,
            "attempts": self.attempts,
            "rtt_ms": None if self.rtt_ms is None else round(self.rtt_ms, 1),
        }


def conventions_for(vehicle: VehicleInfo, forced: str | None = None) -> str:
    return forced or vehicle.autopilot_name


def _item_message(link: Link, target: VehicleInfo, seq: int, item: MissionItem, mission_type: int):
    return item_message(link.mav, target.system_id, target.component_id, seq, item, mission_type)


def _home_item(mission: Mission) -> MissionItem:
    lat, lon, alt = mission.planned_home
    return MissionItem(
        mavlink.MAV_CMD_NAV_WAYPOINT, mavlink.MAV_FRAME_GLOBAL, x=deg_e7(lat), y=deg_e7(lon), z=float(alt)
    )


def wire_items(mission: Mission, conventions: str) -> list[MissionItem]:
    """The items as sent: with ArduPilot's home at seq 0 for a flight plan."""
    items = list(mission.items)
    if conventions == "ardupilot" and mission.type_name == "mission":
        items = [_home_item(mission), *_shift_jumps(items, +1)]
    return items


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


def same_items(sent: list[MissionItem], got: list[MissionItem], conventions: str) -> str | None:
    """None if the vehicle holds what was sent (within its rounding), else what differs."""
    if len(sent) != len(got):
        return f"vehicle holds {len(got)} items, {len(sent)} were sent"
    rounding = conventions == "ardupilot"
    z_tol, p_tol = (0.011, 0.011) if rounding else (1e-4, 1e-5)
    for seq, (a, b) in enumerate(zip(sent, got, strict=True)):
        if a.command != b.command:
            return f"item {seq}: command {a.name} sent, {b.name} stored"
        if _FRAME_NORMAL.get(a.frame, a.frame) != _FRAME_NORMAL.get(b.frame, b.frame) and not (
            rounding and a.frame == mavlink.MAV_FRAME_MISSION
        ):
            return f"item {seq}: frame {a.frame} sent, {b.frame} stored"
        if (a.x, a.y) != (b.x, b.y) and (a.is_global or not rounding):
            return f"item {seq}: position ({a.x}, {a.y}) sent, ({b.x}, {b.y}) stored"
        if not _close(a.z, b.z, z_tol):
            return f"item {seq}: z {a.z} sent, {b.z} stored"
        for k, (pa, pb) in enumerate(zip(a.params(), b.params(), strict=True), 1):
            if not _close(pa, pb, p_tol * max(1.0, abs(pa))):
                return f"item {seq}: param{k} {pa} sent, {pb} stored"
    return None


class MissionClient:
    """Mission protocol client for one vehicle on a ``Link``."""

    def __init__(self, link: Link, target: VehicleInfo, conventions: str | None = None) -> None:
        self.link = link
        self.target = target
        self.conventions = conventions_for(target, conventions)
        # one estimate of the link serves every exchange; the spec's values are where an
        # unmeasured exchange starts and what no timeout exceeds
        self.rtt = RttEstimator(ITEM_TIMEOUT_S, DEFAULT_TIMEOUT_S)
        self._lock = threading.Lock()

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

    # --- upload -------------------------------------------------------------------------
    def upload(
        self,
        mission: Mission,
        *,
        verify: bool = True,
        progress: Progress | None = None,
        cancel: threading.Event | None = None,
    ) -> TransferResult:
        """Upload ``mission`` (replacing the vehicle's one of the same type); raises on failure."""
        with self._lock:
            started = time.monotonic()
            items = wire_items(mission, self.conventions)
            retries_total, attempts, final_ack_lost = 0, 0, False
            phases: dict[str, float] = {}
            verified = False
            while True:
                attempts += 1
                t0 = time.monotonic()
                accepted, retries, opaque = self._upload_once(items, mission.mission_type, progress, cancel)
                phases["upload"] = phases.get("upload", 0.0) + time.monotonic() - t0
                retries_total += retries
                final_ack_lost = not accepted
                if verify:
                    t0 = time.monotonic()
                    self._settle()
                    got, dl_retries = self._download_items(mission.mission_type, progress, cancel)
                    phases["verify"] = phases.get("verify", 0.0) + time.monotonic() - t0
                    retries_total += dl_retries
                    diff = same_items(items, got, self.conventions)
                    if diff is None:
                        verified = True
                        break
                    if accepted:
                        raise VerificationFailed(f"upload verification failed: {diff}")
                elif accepted:
                    break
                if attempts >= MAX_UPLOAD_ATTEMPTS:
                    raise TransferTimeout(
                        f"upload of {len(mission)} items: the vehicle's final acknowledgement never "
                        f"arrived in {attempts} attempts"
                    )
            return TransferResult(
                True,
                len(mission),
                time.monotonic() - started,
                retries_total,
                verified=verified,
                final_ack_lost=final_ack_lost,
                attempts=attempts,
                rtt_ms=self._rtt_ms(),
                opaque_id=opaque,
                phases_s=phases,
            )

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

    def _upload_once(self, items, mission_type, progress, cancel) -> tuple[bool, int, int | None]:
        """One MISSION_COUNT ... MISSION_ACK exchange. True if ACCEPTED arrived; False if every
        item went out but the final ACK did not come back."""
        link, tgt, n = self.link, self.target, len(items)
        sub = link.subscribe({"MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"})
        try:
            count_msg = link.mav.mission_count_encode(tgt.system_id, tgt.component_id, n, mission_type)
            link.send(count_msg)
            # what went out last (-1: MISSION_COUNT), when it first went, how often
            last_seq, last_msg, last_sent_at, sends_of_last = -1, count_msg, time.monotonic(), 1
            last_any_send_at = last_sent_at
            highest = -1  # highest seq the vehicle has requested
            sent_through = -1  # highest seq sent (a look-ahead may run one past ``highest``)
            retries = step_retries = rejections = 0
            while True:
                if cancel is not None and cancel.is_set():
                    self._cancel_on_vehicle(mission_type)
                    raise TransferCancelled("upload cancelled by the operator; the vehicle keeps its mission")
                est = self.rtt
                timeout_s = self._timeout(opening=highest < 0)
                msg = sub.get(timeout_s)
                if msg is None:
                    if sent_through == n - 1 and step_retries >= FINAL_ACK_RETRIES:
                        return False, retries, None
                    retries += 1
                    step_retries += 1
                    if step_retries > MAX_RETRIES_PER_STEP:
                        self._cancel_on_vehicle(mission_type)
                        where = "MISSION_COUNT" if highest < 0 else f"item {highest}"
                        raise TransferTimeout(
                            f"upload timed out: no reply to {where} after {MAX_RETRIES_PER_STEP} retries "
                            f"(timeout {timeout_s * 1000:.0f} ms)"
                        )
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
                            return True, retries, getattr(msg, "opaque_id", None)
                        continue  # a stale ACK of an earlier transfer
                    if result == mavlink.MAV_MISSION_INVALID_SEQUENCE:
                        continue  # out-of-sequence is recoverable (spec); ArduPilot sends it often
                    if sent_through == n - 1 and sends_of_last > 1:
                        # the vehicle had finished and now refuses our repeat of the last item
                        return False, retries, None
                    if not _is_reply(est, last_any_send_at):
                        continue
                    rejections += 1
                    if rejections >= REJECTIONS_TO_FAIL:
                        raise TransferRejected(
                            f"vehicle rejected the upload: {enum_description('MAV_MISSION_RESULT', result)}"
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
                    highest, step_retries = seq, 0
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

    # --- download -----------------------------------------------------------------------
    def download(
        self,
        mission_type: int = mavlink.MAV_MISSION_TYPE_MISSION,
        *,
        progress: Progress | None = None,
        cancel: threading.Event | None = None,
    ) -> Mission:
        with self._lock:
            items, _ = self._download_items(mission_type, progress, cancel)
        if self.conventions == "ardupilot" and mission_type == mavlink.MAV_MISSION_TYPE_MISSION and items:
            home = items[0]
            return Mission(
                tuple(_shift_jumps(items[1:], -1)), mission_type, home=(home.lat_deg, home.lon_deg, home.z)
            )
        return Mission(tuple(items), mission_type)

    def _exchange(
        self, sub, request, accept: Callable, opening: bool, what: str, mission_type: int, cancel
    ) -> tuple[object, int]:
        """Send ``request`` until a message ``accept`` takes arrives; (message, retries)."""
        est = self.rtt
        self.link.send(request)
        sent_at, sends, retries, _rejections = time.monotonic(), 1, 0, 0
        while True:
            if cancel is not None and cancel.is_set():
                self._cancel_on_vehicle(mission_type)
                raise TransferCancelled("download cancelled by the operator")
            msg = sub.get(self._timeout(opening))
            if msg is None:
                retries += 1
                if retries > MAX_RETRIES_PER_STEP:
                    raise TransferTimeout(
                        f"download timed out waiting for {what} after {MAX_RETRIES_PER_STEP} retries"
                    )
                est.on_timeout()
                self.link.send(request)
                sends += 1
                continue
            if not self._ours(msg, mission_type):
                continue
            if msg.get_type() == "MISSION_ACK":
                if msg.type in (mavlink.MAV_MISSION_ACCEPTED, mavlink.MAV_MISSION_INVALID_SEQUENCE):
                    continue
                raise TransferRejected(
                    f"vehicle refused the download: {enum_description('MAV_MISSION_RESULT', msg.type)}"
                )
            if accept(msg):
                if sends == 1:
                    est.sample(time.monotonic() - sent_at)
                return msg, retries

    def _download_items(self, mission_type, progress, cancel) -> tuple[list[MissionItem], int]:
        """All items of ``mission_type``. A download that stalls (the vehicle abandoned the
        transfer: MAVSDK's server does after a few re-requests of one item) restarts from
        MISSION_REQUEST_LIST and item 0, as the spec's in-order requests require, up to
        ``MAX_UPLOAD_ATTEMPTS`` times."""
        retries = 0
        for attempt in range(1, MAX_UPLOAD_ATTEMPTS + 1):
            got: dict[int, MissionItem] = {}
            try:
                n, r = self._download_pass(mission_type, got, progress, cancel)
                return [got[k] for k in range(n)], retries + r
            except TransferTimeout:
                if attempt == MAX_UPLOAD_ATTEMPTS:
                    raise
                retries += MAX_RETRIES_PER_STEP

    def _download_pass(self, mission_type, got: dict[int, MissionItem], progress, cancel) -> tuple[int, int]:
        link, tgt = self.link, self.target
        sub = link.subscribe({"MISSION_COUNT", "MISSION_ITEM_INT", "MISSION_ITEM", "MISSION_ACK"})
        try:
            req = link.mav.mission_request_list_encode(tgt.system_id, tgt.component_id, mission_type)
            count, retries = self._exchange(
                sub,
                req,
                lambda m: m.get_type() == "MISSION_COUNT",
                True,
                "MISSION_COUNT",
                mission_type,
                cancel,
            )
            n = count.count
            for seq in range(n):
                req = link.mav.mission_request_int_encode(tgt.system_id, tgt.component_id, seq, mission_type)
                msg, r = self._exchange(
                    sub,
                    req,
                    lambda m, s=seq: m.get_type() in ("MISSION_ITEM_INT", "MISSION_ITEM") and m.seq == s,
                    False,
                    f"item {seq}",
                    mission_type,
                    cancel,
                )
                retries += r
                got[seq] = item_from_message(msg)
                if progress is not None:
                    progress("download", seq + 1, n)
            link.send(
                link.mav.mission_ack_encode(
                    tgt.system_id, tgt.component_id, mavlink.MAV_MISSION_ACCEPTED, mission_type
                )
            )
            return n, retries
        finally:
            link.unsubscribe(sub)

    # --- clear --------------------------------------------------------------------------
    def clear(self, mission_type: int = mavlink.MAV_MISSION_TYPE_MISSION) -> TransferResult:
        with self._lock:
            started = time.monotonic()
            sub = self.link.subscribe({"MISSION_ACK"})
            try:
                req = self.link.mav.mission_clear_all_encode(
                    self.target.system_id, self.target.component_id, mission_type
                )
                self.link.send(req)
                retries = 0
                while True:
                    msg = sub.get(self._timeout(opening=True))
                    if msg is None:
                        retries += 1
                        if retries > MAX_RETRIES_PER_STEP:
                            raise TransferTimeout("clear timed out: no MISSION_ACK")
                        self.rtt.on_timeout()
                        self.link.send(req)
                        continue
                    if not self._ours(msg, mission_type):
                        continue
                    if msg.type == mavlink.MAV_MISSION_ACCEPTED:
                        return TransferResult(True, 0, time.monotonic() - started, retries, verified=False)
                    raise TransferRejected(
                        f"vehicle refused to clear: {enum_name('MAV_MISSION_RESULT', msg.type)}"
                    )
            finally:
                self.link.unsubscribe(sub)
