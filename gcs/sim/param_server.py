"""The vehicle side of the parameter protocol, for the few parameters the simulator honours.

It answers PARAM_REQUEST_READ (by name or index), PARAM_REQUEST_LIST and PARAM_SET with
PARAM_VALUE, as ArduPilot does: a set of an unknown name is ignored, a set is echoed with
the value now held, values travel as float32 (ArduPilot's cast encoding).
"""

from __future__ import annotations

from gcs.conventions import float32
from gcs.mavlink import mavlink

INT_TYPE = mavlink.MAV_PARAM_TYPE_INT32
REAL_TYPE = mavlink.MAV_PARAM_TYPE_REAL32


def _name(raw) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode(errors="replace")
    return raw.rstrip("\0")


class ParamServer:
    def __init__(self, conn, table: dict[str, tuple[float, int]]) -> None:
        """``table``: name -> (value, MAV_PARAM_TYPE)."""
        self.conn = conn
        self.values = {k: float32(v) for k, (v, _t) in table.items()}
        self.types = {k: t for k, (_v, t) in table.items()}
        self._names = list(table)

    def __getitem__(self, name: str) -> float:
        return self.values[name]

    def handle(self, msg) -> bool:
        kind = msg.get_type()
        if kind not in ("PARAM_REQUEST_READ", "PARAM_REQUEST_LIST", "PARAM_SET"):
            return False
        if getattr(msg, "target_system", 0) not in (0, self.conn.mav.srcSystem):
            return True
        if kind == "PARAM_REQUEST_LIST":
            for name in self._names:
                self._send(name)
        elif kind == "PARAM_REQUEST_READ":
            name = _name(msg.param_id)
            if msg.param_index >= 0 and msg.param_index < len(self._names):
                name = self._names[msg.param_index]
            if name in self.values:
                self._send(name)
        else:
            name = _name(msg.param_id)
            if name in self.values:
                value = float32(msg.param_value)
                if self.types[name] != REAL_TYPE:
                    value = float(int(value))
                self.values[name] = value
                self._send(name)
        return True

    def _send(self, name: str) -> None:
        self.conn.mav.param_value_send(
            name.encode(), self.values[name], self.types[name], len(self._names), self._names.index(name)
        )


def sim_parameters() -> dict[str, tuple[float, int]]:
    """The parameters the simulator keeps, under ArduPilot's names: FENCE_TOTAL and
    RALLY_TOTAL (they size the legacy FENCE_POINT and RALLY_POINT lists) and FENCE_ACTION
    (kept, as a ground station sets it around a fence upload; the simulator enforces no
    fence)."""
    return {"FENCE_TOTAL": (0.0, INT_TYPE), "FENCE_ACTION": (1.0, INT_TYPE), "RALLY_TOTAL": (0.0, INT_TYPE)}
