"""Vehicle parameters over the MAVLink parameter protocol: one, or the whole list.

``ParamClient.get`` sends PARAM_REQUEST_READ by name and waits for the PARAM_VALUE of that
name; ``fetch_all`` asks for the whole list (PARAM_REQUEST_LIST) and then, by index, for
every entry the stream lost, until each of ``param_count`` has arrived; ``set`` sends
PARAM_SET and succeeds only when the vehicle echoes the new value (the spec's
confirmation: a vehicle that refuses a value echoes the old one). All re-send after a
timeout that follows the measured round trip (``gcs.rtt``) until ``stall_timeout_s``
passes without progress, the same standard as the mission transfer. Values travel as the
vehicle's float32, as ArduPilot encodes every type (a "cast", not bytewise).

The legacy fence and rally protocols need FENCE_TOTAL / RALLY_TOTAL and FENCE_ACTION;
``vantage param`` builds on the same client.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from gcs.conventions import float32
from gcs.link import Link, VehicleInfo
from gcs.mavlink import mavlink
from gcs.rtt import RttEstimator
from planning.errors import ExitCode, InputError, VantageError

PARAM_TIMEOUT_S = 1.0
STALL_TIMEOUT_S = 20.0


class ParamError(VantageError):
    exit_code = ExitCode.TIMEOUT


@dataclass(frozen=True)
class ParamValue:
    name: str
    value: float  # as the vehicle holds it (float32; an integer type's value is whole)
    type: int  # MAV_PARAM_TYPE
    index: int

    @property
    def is_integer(self) -> bool:
        return self.type != mavlink.MAV_PARAM_TYPE_REAL32 and self.type != mavlink.MAV_PARAM_TYPE_REAL64


LIST_QUIET_S = 0.5  # the list stream has paused this long: ask for what is missing
LIST_WINDOW = 8  # PARAM_REQUEST_READs by index outstanding at once


def _name(msg) -> str:
    raw = msg.param_id
    if isinstance(raw, bytes):
        raw = raw.decode(errors="replace")
    return raw.rstrip("\0")


def _check_name(name: str) -> str:
    if not name or len(name) > 16 or not name.isascii():
        raise InputError(f"parameter name {name!r}: expected 1 to 16 ASCII characters")
    return name.upper()


class ParamClient:
    def __init__(self, link: Link, target: VehicleInfo, stall_timeout_s: float = STALL_TIMEOUT_S) -> None:
        self.link, self.target = link, target
        self.stall_timeout_s = stall_timeout_s
        self.rtt = RttEstimator(PARAM_TIMEOUT_S / 4, PARAM_TIMEOUT_S)
        self.retries = 0
        self.types: dict[str, int] = {}

    def _await(self, name: str, send, accept) -> float:
        sub = self.link.subscribe({"PARAM_VALUE"})
        try:
            send()
            sent_at = first_sent = time.monotonic()
            sends = 1
            while True:
                msg = sub.get(self.rtt.timeout_s)
                if msg is None:
                    if time.monotonic() - first_sent > self.stall_timeout_s:
                        raise ParamError(
                            f"parameter {name}: no PARAM_VALUE from vehicle {self.target.system_id} "
                            f"in {self.stall_timeout_s:g} s ({sends} requests)"
                        )
                    self.retries += 1
                    self.rtt.on_timeout()
                    send()
                    sends += 1
                    continue
                if msg.get_srcSystem() != self.target.system_id or _name(msg) != name:
                    continue
                self.types[name] = msg.param_type
                if accept(msg.param_value):
                    if sends == 1:
                        self.rtt.sample(time.monotonic() - sent_at)
                    return float(msg.param_value)
        finally:
            self.link.unsubscribe(sub)

    def fetch_all(self, progress=None) -> dict[str, ParamValue]:
        """Every parameter of the vehicle, by name. The list ArduPilot streams in answer to
        PARAM_REQUEST_LIST loses entries on a lossy link; each missing index is then asked
        for on its own, a window at a time, re-asked on a timeout, until all have come or
        ``stall_timeout_s`` passes with none new (``ParamError``, naming what is missing)."""
        sub = self.link.subscribe({"PARAM_VALUE"})
        got: dict[int, ParamValue] = {}
        count: int | None = None
        asked: dict[int, float] = {}  # index -> when it was last asked for
        filling = False  # the list stream has paused: asking for the gaps by index
        t = self.target
        try:
            self.link.send(self.link.mav.param_request_list_encode(t.system_id, t.component_id))
            last_new = last_any = time.monotonic()
            while count is None or len(got) < count:
                msg = sub.get(0.05)
                now = time.monotonic()
                if msg is not None and msg.get_srcSystem() == t.system_id:
                    last_any = now
                    count = msg.param_count if count is None else count
                    if 0 <= msg.param_index < msg.param_count and msg.param_index not in got:
                        name = _name(msg)
                        got[msg.param_index] = ParamValue(
                            name, float(msg.param_value), msg.param_type, msg.param_index
                        )
                        self.types[name] = msg.param_type
                        asked.pop(msg.param_index, None)
                        last_new = now
                        if progress is not None:
                            progress(len(got), count)
                    continue
                if now - last_new > self.stall_timeout_s:
                    missing = "all" if count is None else f"{count - len(got)} of {count}"
                    raise ParamError(
                        f"parameter list: {missing} missing after {self.stall_timeout_s:g} s without progress"
                    )
                if count is None:
                    if now - last_any > 2 * PARAM_TIMEOUT_S:  # the list request itself was lost
                        self.retries += 1
                        self.link.send(self.link.mav.param_request_list_encode(t.system_id, t.component_id))
                        last_any = now
                    continue
                if not filling and now - last_any < LIST_QUIET_S:
                    continue  # the stream is still flowing
                filling = True
                timeout = self.rtt.timeout_s
                due = [k for k in range(count) if k not in got and now - asked.get(k, -1e9) > timeout]
                outstanding = sum(1 for k, at in asked.items() if now - at <= timeout)
                for k in due[: max(LIST_WINDOW - outstanding, 0)]:
                    if k in asked:
                        self.retries += 1
                    asked[k] = now
                    self.link.send(
                        self.link.mav.param_request_read_encode(t.system_id, t.component_id, b"", k)
                    )
            return {p.name: p for p in sorted(got.values(), key=lambda p: p.index)}
        finally:
            self.link.unsubscribe(sub)

    def get(self, name: str) -> float:
        name = _check_name(name)

        def send() -> None:
            self.link.send(
                self.link.mav.param_request_read_encode(
                    self.target.system_id, self.target.component_id, name.encode(), -1
                )
            )

        return self._await(name, send, lambda _v: True)

    def set(self, name: str, value: float) -> float:
        """Set ``name`` and return the value the vehicle confirmed; ``ParamError`` if it kept another."""
        name = _check_name(name)
        wanted = float32(float(value))
        ptype = self.types.get(name, mavlink.MAV_PARAM_TYPE_REAL32)
        echoes: list[float] = []

        def send() -> None:
            self.link.send(
                self.link.mav.param_set_encode(
                    self.target.system_id, self.target.component_id, name.encode(), wanted, ptype
                )
            )

        def accept(v: float) -> bool:
            echoes.append(v)
            # an integer parameter comes back as the integer it was stored as
            return abs(v - wanted) <= 1e-6 * max(1.0, abs(wanted)) or len(echoes) >= 3

        got = self._await(name, send, accept)
        if abs(got - wanted) > 1e-6 * max(1.0, abs(wanted)):
            raise ParamError(f"parameter {name}: set to {value:g}, the vehicle keeps {got:g}")
        return got
