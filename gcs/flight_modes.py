"""Flight modes by name, as ArduPilot and PX4 number them, and what each one does.

The numbers come from pymavlink's own tables (``mode_mapping_acm`` for ArduCopter,
``mode_mapping_apm`` for ArduPlane, ``px4_map`` for PX4), so the GCS and the simulator
agree with every other MAVLink tool. PX4 packs its main and sub mode into the
HEARTBEAT's ``custom_mode`` (main << 16 | sub << 24); ArduPilot uses the mode number.

``behaviour`` folds the many modes into the few things the simulator's flight models
do: fly the mission, follow guided targets, hold position, return, land, take off.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

from gcs.conventions import Autopilot
from gcs.mavlink import mavlink, mavutil
from missions.behaviour import Behaviour
from planning.errors import InputError

AUTO, GUIDED, HOLD = Behaviour.AUTO, Behaviour.GUIDED, Behaviour.HOLD
RTL, LAND, TAKEOFF = Behaviour.RTL, Behaviour.LAND, Behaviour.TAKEOFF

_ARDUPILOT_BEHAVIOUR = {
    "AUTO": AUTO,
    "GUIDED": GUIDED,
    "RTL": RTL,
    "SMART_RTL": RTL,
    "AUTO_RTL": RTL,
    "QRTL": RTL,
    "LAND": LAND,
    "QLAND": LAND,
    "TAKEOFF": TAKEOFF,
}
# ArduCopter's modes that fly the pilot's sticks (with nobody on them they sink and land)
ARDUCOPTER_PILOT_MODES = frozenset(
    {"STABILIZE", "ACRO", "ALT_HOLD", "LOITER", "CIRCLE", "DRIFT", "SPORT", "POSHOLD", "FLOWHOLD", "ZIGZAG"}
)
_PX4_BEHAVIOUR = {"MISSION": AUTO, "OFFBOARD": GUIDED, "RTL": RTL, "LAND": LAND, "TAKEOFF": TAKEOFF}


@dataclass(frozen=True)
class FlightMode:
    name: str
    base_mode: int  # with MAV_MODE_FLAG_CUSTOM_MODE_ENABLED; armed flag added separately
    custom_mode: int  # as in HEARTBEAT.custom_mode
    main_mode: int  # DO_SET_MODE param2
    sub_mode: int  # DO_SET_MODE param3 (PX4)
    behaviour: Behaviour


def is_plane(mav_type: int) -> bool:
    return mav_type == mavlink.MAV_TYPE_FIXED_WING


@cache
def modes(autopilot: str, mav_type: int) -> dict[str, FlightMode]:
    """Every mode of that autopilot and vehicle type, by upper-case name."""
    custom = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    out: dict[str, FlightMode] = {}
    if autopilot == Autopilot.PX4:
        for name, (base, main, sub) in mavutil.px4_map.items():
            packed = (main << 16) | (sub << 24)
            out[name] = FlightMode(name, base | custom, packed, main, sub, _PX4_BEHAVIOUR.get(name, HOLD))
        return out
    table = mavutil.mode_mapping_apm if is_plane(mav_type) else mavutil.mode_mapping_acm
    for number, name in table.items():
        out[name] = FlightMode(name, custom, number, number, 0, _ARDUPILOT_BEHAVIOUR.get(name, HOLD))
    return out


# ArduPilot's modes by the release that added them (pymavlink's table holds today's list);
# ArduCopter's mode.h and ArduPlane's defines.h by release tag. AUTOROTATE flies only on
# a traditional helicopter. Never selectable: numbers long removed (POSITION, OF_LOITER)
# and ArduPlane's INITIALISING (its state at boot).
Version = tuple[int, int, int]
ARDUCOPTER_SINCE: dict[str, Version] = {
    "ZIGZAG": (4, 0, 0), "SYSTEMID": (4, 0, 0), "AUTOROTATE": (4, 1, 0), "AUTO_RTL": (4, 1, 0),
    "TURTLE": (4, 2, 0), "RATE_ACRO": (4, 6, 0),
}  # fmt: skip
ARDUPLANE_SINCE: dict[str, Version] = {
    "TAKEOFF": (4, 0, 0), "QACRO": (4, 0, 0), "THERMAL": (4, 1, 0), "LOITERALTQLAND": (4, 3, 0),
    "AUTOLAND": (4, 6, 0),
}  # fmt: skip
NEVER_SELECTABLE = frozenset({"POSITION", "OF_LOITER", "INITIALISING"})
HELI_ONLY = frozenset({"AUTOROTATE"})


def selectable_modes(autopilot: str, mav_type: int, version: Version | None) -> list[str]:
    """The modes an operator may pick on this firmware, sorted: the release's own list
    where ``version`` is known (AUTOPILOT_VERSION), else every mode pymavlink knows of.
    QGroundControl does the same from its per-release tables."""
    names = set(modes(autopilot, mav_type))
    if autopilot == Autopilot.PX4:
        return sorted(names)
    since = ARDUPLANE_SINCE if is_plane(mav_type) else ARDUCOPTER_SINCE
    names -= NEVER_SELECTABLE
    if mav_type != mavlink.MAV_TYPE_HELICOPTER:
        names -= HELI_ONLY
    if version is not None:
        names = {n for n in names if version >= since.get(n, (0, 0, 0))}
    return sorted(names)


def mode_named(autopilot: str, mav_type: int, name: str) -> FlightMode:
    table = modes(autopilot, mav_type)
    mode = table.get(name.upper())
    if mode is None:
        raise InputError(
            f"flight mode {name!r} is not a {autopilot} mode for this vehicle; "
            f"known: {', '.join(sorted(table))}"
        )
    return mode


def mode_of(autopilot: str, mav_type: int, custom_mode: int) -> FlightMode | None:
    """The mode a HEARTBEAT's ``custom_mode`` names (None if unknown)."""
    for mode in modes(autopilot, mav_type).values():
        if mode.custom_mode == custom_mode:
            return mode
    return None


def mode_for_command(autopilot: str, mav_type: int, main_mode: int, sub_mode: int) -> FlightMode | None:
    """The mode DO_SET_MODE's params 2 and 3 ask for (None if none matches)."""
    for mode in modes(autopilot, mav_type).values():
        if mode.main_mode == main_mode and (autopilot != Autopilot.PX4 or mode.sub_mode == sub_mode):
            return mode
    return None


def standard_mode_name(autopilot: str, mav_type: int, behaviour: Behaviour | str) -> str:
    """The mode an autopilot uses for a behaviour; ArduPlane has no land mode, it lands from
    a mission. A hold is PX4's Hold (LOITER) and ArduPlane's LOITER circle; on ArduCopter
    it is BRAKE, which holds position whatever the sticks say: its LOITER is a pilot mode
    that climbs and sinks with the throttle stick (SITL's, at rest at its minimum,
    brought a hovering copter down 11 m in 5 s)."""
    if autopilot == Autopilot.PX4:
        table = {
            AUTO: "MISSION",
            GUIDED: "OFFBOARD",
            HOLD: "LOITER",
            RTL: "RTL",
            LAND: "LAND",
            TAKEOFF: "TAKEOFF",
        }
    elif is_plane(mav_type):
        table = {AUTO: "AUTO", GUIDED: "GUIDED", HOLD: "LOITER", RTL: "RTL", TAKEOFF: "TAKEOFF"}
    else:
        table = {AUTO: "AUTO", GUIDED: "GUIDED", HOLD: "BRAKE", RTL: "RTL", LAND: "LAND", TAKEOFF: "GUIDED"}
    if behaviour not in table:
        raise InputError(f"{autopilot} has no {behaviour} mode for this vehicle")
    return table[behaviour]
