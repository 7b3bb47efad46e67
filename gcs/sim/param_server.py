"""The vehicle side of the parameter protocol, for the parameters the simulator honours.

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
    def __init__(self, conn, table: dict[str, tuple[float, int]], on_set=None) -> None:
        """``table``: name -> (value, MAV_PARAM_TYPE); ``on_set(name, value)``: the vehicle
        applies a new value (it is held, and echoed, after it returns)."""
        self.conn = conn
        self.on_set = on_set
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
                if name in READ_ONLY:
                    value = self.values[name]  # kept; the echo says so
                elif self.on_set is not None:
                    self.on_set(name, value)
                self.values[name] = value
                self._send(name)
        return True

    def _send(self, name: str) -> None:
        self.conn.mav.param_value_send(
            name.encode(), self.values[name], self.types[name], len(self._names), self._names.index(name)
        )


GCS_FAILSAFE_DEFAULT_S = 5.0  # ArduCopter 4.0's fixed timeout, FS_GCS_TIMEOUT's default since
READ_ONLY = {"SYSID_THISMAV"}  # ArduPilot takes a new one only after a reboot; the simulator never


def sim_parameters(
    sysid: int,
    is_plane: bool,
    rtl_altitude_m: float,
    gcs_failsafe_s: float | None,
    max_speed_m_s: float,
    px4: bool = False,
) -> dict[str, tuple[float, int]]:
    """The parameters the simulator keeps, under ArduPilot's names and units, each one
    honoured: FENCE_TOTAL and RALLY_TOTAL (they size the legacy FENCE_POINT and RALLY_POINT
    lists), FENCE_ACTION (kept, as a ground station sets it around a fence upload; the
    simulator enforces no fence), SYSID_THISMAV (read only), RTL_ALT (ArduPlane:
    ALT_HOLD_RTL; cm above home), the GCS failsafe (``gcs.gcs_failsafe``: FS_GCS_ENABLE and
    today's FS_GCS_TIMEOUT, or with PX4 conventions NAV_DLL_ACT and COM_DL_LOSS_T) and, on a
    copter, WPNAV_SPEED (cm/s)."""
    on = gcs_failsafe_s is not None
    timeout_s = gcs_failsafe_s if on else GCS_FAILSAFE_DEFAULT_S
    table = {
        "FENCE_TOTAL": (0.0, INT_TYPE),
        "FENCE_ACTION": (1.0, INT_TYPE),
        "RALLY_TOTAL": (0.0, INT_TYPE),
        "SYSID_THISMAV": (float(sysid), INT_TYPE),
        ("ALT_HOLD_RTL" if is_plane else "RTL_ALT"): (round(rtl_altitude_m * 100), INT_TYPE),
    }
    if px4:
        table["NAV_DLL_ACT"] = (2.0 if on else 0.0, INT_TYPE)  # 2: return
        table["COM_DL_LOSS_T"] = (float(timeout_s), REAL_TYPE)
    else:
        table["FS_GCS_ENABLE"] = (1.0 if on else 0.0, INT_TYPE)  # 1: RTL
        table["FS_GCS_TIMEOUT"] = (float(timeout_s), REAL_TYPE)
    if not is_plane:
        table["WPNAV_SPEED"] = (round(max_speed_m_s * 100), REAL_TYPE)
    return table
