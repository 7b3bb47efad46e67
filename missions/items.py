"""Mission items and missions, exactly as the MAVLink mission protocol carries them.

A ``MissionItem`` is a MISSION_ITEM_INT without addressing: command, frame, params 1-4,
``x``/``y`` as the wire's int32 (degrees x 1e7 in global frames) and ``z``. Constructors
for the commands Vantage uses validate their arguments; every item is validated on
construction, and a ``Mission`` checks what spans items (jump targets, fence polygons).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from missions.mavlink_enums import (
    CMD_NAME,
    FENCE_COMMANDS,
    FRAME_NAME,
    GLOBAL_FRAMES,
    MISSION_TYPE_NAME,
    MISSION_TYPES,
    POSITIONAL_COMMANDS,
    RALLY_COMMANDS,
    mavlink,
)
from planning.errors import InputError

DEG_E7 = 1e7
INT32_MAX = 2**31 - 1
# The _INT frames are deprecated (MISSION_ITEM_INT always carries degE7 integers in a
# global frame); ArduPilot 4.0 refuses them with MAV_MISSION_UNSUPPORTED_FRAME, and QGC
# sends and saves 0/3/10. Items given the old numbers (older files, some vehicles'
# downloads) are converted on construction, so one frame number means one thing.
FRAME_OF_DEPRECATED_INT = {
    mavlink.MAV_FRAME_GLOBAL_INT: mavlink.MAV_FRAME_GLOBAL,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT: mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT,
}


MAX_ITEMS = 65_535  # MISSION_COUNT.count is a uint16
# commands that cannot be flown without the position in params 5-7 (a take-off, a landing
# or an RTL without one means "here"; a waypoint without one is a broken file)
NEEDS_POSITION = (
    {
        mavlink.MAV_CMD_NAV_WAYPOINT,
        mavlink.MAV_CMD_NAV_SPLINE_WAYPOINT,
        mavlink.MAV_CMD_NAV_LOITER_UNLIM,
        mavlink.MAV_CMD_NAV_LOITER_TURNS,
        mavlink.MAV_CMD_NAV_LOITER_TIME,
        mavlink.MAV_CMD_NAV_LOITER_TO_ALT,
        mavlink.MAV_CMD_DO_SET_ROI_LOCATION,
    }
    | FENCE_COMMANDS
    | RALLY_COMMANDS
)


def deg_e7(value_deg: float) -> int:
    return round(value_deg * DEG_E7)


def xy_from_params(command: int, frame: int, p5: float, p6: float, where: str) -> tuple[int, int]:
    """``x``, ``y`` of an item given as a file gives params 5 and 6 (degrees in a global
    frame): NaN (a file's null) means "here" only for a command that may go without a
    position; anything infinite, or a missing position a command needs, is refused."""
    name = CMD_NAME.get(command, str(command)).removeprefix("MAV_CMD_")
    if math.isinf(p5) or math.isinf(p6):
        raise InputError(f"{where} ({name}): params 5-6 must be finite, got ({p5}, {p6})")
    if math.isnan(p5) or math.isnan(p6):
        if frame in GLOBAL_FRAMES and command in NEEDS_POSITION:
            raise InputError(f"{where} ({name}): latitude/longitude missing (null or NaN): ({p5}, {p6})")
        p5, p6 = (0.0 if math.isnan(p5) else p5), (0.0 if math.isnan(p6) else p6)
    if frame in GLOBAL_FRAMES:
        if abs(p5) > 90 or abs(p6) > 180:
            raise InputError(f"{where} ({name}): latitude/longitude ({p5}, {p6}) outside -90..90 / -180..180")
        return deg_e7(p5), deg_e7(p6)
    if abs(p5) > INT32_MAX or abs(p6) > INT32_MAX:
        raise InputError(f"{where} ({name}): params 5-6 ({p5}, {p6}) do not fit an int32")
    return int(p5), int(p6)


# a position's altitude no aircraft of this tool flies outside (below the Dead Sea shore, above
# a fixed-wing's ceiling): a typo in feet for metres, or cm for m, is caught here
ALTITUDE_RANGE_M = (-500.0, 20_000.0)


@dataclass(frozen=True)
class MissionItem:
    command: int
    frame: int = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    x: int = 0
    y: int = 0
    z: float = 0.0
    autocontinue: bool = True

    def __post_init__(self) -> None:
        if self.command not in CMD_NAME:
            raise InputError(f"mission item: unknown MAV_CMD {self.command}")
        if self.frame not in FRAME_NAME:
            raise InputError(f"mission item {self.name}: unknown MAV_FRAME {self.frame}")
        if self.frame in FRAME_OF_DEPRECATED_INT:
            object.__setattr__(self, "frame", FRAME_OF_DEPRECATED_INT[self.frame])
        for name in ("param1", "param2", "param3", "param4", "z"):
            v = getattr(self, name)
            if not isinstance(v, int | float) or (math.isinf(v)):
                raise InputError(
                    f"mission item {self.name}: {name} must be a finite number or NaN, got {v!r}"
                )
        for name in ("x", "y"):
            v = getattr(self, name)
            if not isinstance(v, int) or abs(v) > INT32_MAX:
                raise InputError(f"mission item {self.name}: {name} must be an int32, got {v!r}")
        if self.is_global and self.command in POSITIONAL_COMMANDS:
            if abs(self.x) > 90 * DEG_E7:
                raise InputError(f"mission item {self.name}: latitude {self.x / DEG_E7} outside -90..90")
            if abs(self.y) > 180 * DEG_E7:
                raise InputError(f"mission item {self.name}: longitude {self.y / DEG_E7} outside -180..180")
            if math.isfinite(self.z) and not ALTITUDE_RANGE_M[0] <= self.z <= ALTITUDE_RANGE_M[1]:
                raise InputError(
                    f"mission item {self.name}: altitude {self.z:g} m outside"
                    f" {ALTITUDE_RANGE_M[0]:g}..{ALTITUDE_RANGE_M[1]:g} m"
                )

    @property
    def name(self) -> str:
        return CMD_NAME.get(self.command, str(self.command)).removeprefix("MAV_CMD_")

    @property
    def is_global(self) -> bool:
        return self.frame in GLOBAL_FRAMES

    @property
    def lat_deg(self) -> float:
        return self.x / DEG_E7

    @property
    def lon_deg(self) -> float:
        return self.y / DEG_E7

    @property
    def has_position(self) -> bool:
        return self.is_global and self.command in POSITIONAL_COMMANDS and not (self.x == 0 and self.y == 0)

    def params(self) -> tuple[float, float, float, float]:
        return (self.param1, self.param2, self.param3, self.param4)


def _global(
    command: int,
    lat: float,
    lon: float,
    alt: float,
    *params: float,
    frame: int = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
) -> MissionItem:
    p = [*params, 0.0, 0.0, 0.0, 0.0][:4]
    if not (math.isfinite(lat) and math.isfinite(lon) and math.isfinite(alt)):
        raise InputError(f"{CMD_NAME[command]}: position must be finite, got ({lat}, {lon}, {alt})")
    return MissionItem(command, frame, *p, x=deg_e7(lat), y=deg_e7(lon), z=float(alt))


def takeoff(lat: float, lon: float, alt_m: float, pitch_deg: float = 0.0) -> MissionItem:
    return _global(mavlink.MAV_CMD_NAV_TAKEOFF, lat, lon, alt_m, pitch_deg, 0.0, 0.0, math.nan)


def waypoint(
    lat: float,
    lon: float,
    alt_m: float,
    hold_s: float = 0.0,
    accept_radius_m: float = 0.0,
    yaw_deg: float = math.nan,
) -> MissionItem:
    if hold_s < 0 or accept_radius_m < 0:
        raise InputError("waypoint: hold_s and accept_radius_m must be >= 0")
    return _global(mavlink.MAV_CMD_NAV_WAYPOINT, lat, lon, alt_m, hold_s, accept_radius_m, 0.0, yaw_deg)


def loiter_unlimited(lat: float, lon: float, alt_m: float, radius_m: float = 0.0) -> MissionItem:
    return _global(mavlink.MAV_CMD_NAV_LOITER_UNLIM, lat, lon, alt_m, 0.0, 0.0, radius_m, math.nan)


def loiter_time(lat: float, lon: float, alt_m: float, time_s: float, radius_m: float = 0.0) -> MissionItem:
    if time_s < 0:
        raise InputError("loiter_time: time_s must be >= 0")
    return _global(mavlink.MAV_CMD_NAV_LOITER_TIME, lat, lon, alt_m, time_s, 0.0, radius_m, math.nan)


def loiter_turns(lat: float, lon: float, alt_m: float, turns: float, radius_m: float = 0.0) -> MissionItem:
    if turns <= 0:
        raise InputError("loiter_turns: turns must be > 0")
    return _global(mavlink.MAV_CMD_NAV_LOITER_TURNS, lat, lon, alt_m, turns, 0.0, radius_m, math.nan)


def land(lat: float = 0.0, lon: float = 0.0, alt_m: float = 0.0) -> MissionItem:
    """Land at (lat, lon); (0, 0) means where the vehicle is."""
    return _global(mavlink.MAV_CMD_NAV_LAND, lat, lon, alt_m, 0.0, 0.0, 0.0, math.nan)


def return_to_launch() -> MissionItem:
    return MissionItem(mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH, mavlink.MAV_FRAME_MISSION)


def do_jump(target_seq: int, repeat: int) -> MissionItem:
    """Jump to item ``target_seq`` (0-based, in this mission) ``repeat`` times (-1: forever)."""
    if target_seq < 0 or repeat < -1:
        raise InputError("do_jump: target_seq must be >= 0 and repeat >= -1")
    return MissionItem(mavlink.MAV_CMD_DO_JUMP, mavlink.MAV_FRAME_MISSION, float(target_seq), float(repeat))


def do_set_roi_location(lat: float, lon: float, alt_m: float) -> MissionItem:
    return _global(mavlink.MAV_CMD_DO_SET_ROI_LOCATION, lat, lon, alt_m)


def gimbal_pitch_yaw(pitch_deg: float, yaw_deg: float, flags: int = 0) -> MissionItem:
    """DO_GIMBAL_MANAGER_PITCHYAW (gimbal protocol v2)."""
    if not -90 <= pitch_deg <= 90:
        raise InputError("gimbal_pitch_yaw: pitch_deg must be within -90..90")
    return MissionItem(
        mavlink.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW,
        mavlink.MAV_FRAME_MISSION,
        float(pitch_deg),
        float(yaw_deg),
        math.nan,
        math.nan,
        x=int(flags),
        y=0,
        z=0.0,
    )


def do_mount_control(pitch_deg: float, roll_deg: float = 0.0, yaw_deg: float = 0.0) -> MissionItem:
    """The legacy (gimbal v1) mount command every ArduPilot takes: pitch, roll, yaw in params
    1-3 and the mount mode in param 7 (MAVLink targeting). ArduPilot 4.0.7 SITL keeps the
    three angles and returns 0 for the mode."""
    return MissionItem(
        mavlink.MAV_CMD_DO_MOUNT_CONTROL,
        mavlink.MAV_FRAME_MISSION,
        float(pitch_deg),
        float(roll_deg),
        float(yaw_deg),
        0.0,
        x=0,
        y=0,
        z=float(mavlink.MAV_MOUNT_MODE_MAVLINK_TARGETING),
    )


def image_start_capture(interval_s: float = 0.0, count: int = 1, component_id: int = 0) -> MissionItem:
    if interval_s < 0 or count < 0:
        raise InputError("image_start_capture: interval_s and count must be >= 0")
    return MissionItem(
        mavlink.MAV_CMD_IMAGE_START_CAPTURE,
        mavlink.MAV_FRAME_MISSION,
        float(component_id),
        float(interval_s),
        float(count),
        0.0,
    )


def do_set_roi(lat: float, lon: float, alt_m: float) -> MissionItem:
    """The legacy DO_SET_ROI (MAV_ROI_LOCATION): point the camera mount at a location. The
    one camera-pointing item ArduPlane 4.0 both takes and flies (its DO_SET_ROI_LOCATION is
    refused, and running a DO_MOUNT_CONTROL stops 4.0.7 SITL)."""
    return _global(mavlink.MAV_CMD_DO_SET_ROI, lat, lon, alt_m, float(mavlink.MAV_ROI_LOCATION))


def do_digicam_control(shoot: bool = True) -> MissionItem:
    """The legacy (camera protocol v1) shutter command every ArduPilot takes in a mission;
    param 5 (``x`` on the wire) 1 takes one picture."""
    return MissionItem(mavlink.MAV_CMD_DO_DIGICAM_CONTROL, mavlink.MAV_FRAME_MISSION, x=int(shoot))


def do_set_cam_trigg_dist(distance_m: float, shutter: int = 0, trigger_now: bool = True) -> MissionItem:
    if distance_m < 0:
        raise InputError("do_set_cam_trigg_dist: distance_m must be >= 0")
    return MissionItem(
        mavlink.MAV_CMD_DO_SET_CAM_TRIGG_DIST,
        mavlink.MAV_FRAME_MISSION,
        float(distance_m),
        float(shutter),
        float(trigger_now),
    )


def fence_polygon_vertex(lat: float, lon: float, vertex_count: int, inclusion: bool = True) -> MissionItem:
    if vertex_count < 3:
        raise InputError("fence polygon needs at least 3 vertices")
    cmd = (
        mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION
        if inclusion
        else mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION
    )
    return _global(cmd, lat, lon, 0.0, float(vertex_count), frame=mavlink.MAV_FRAME_GLOBAL)


def fence_circle(lat: float, lon: float, radius_m: float, inclusion: bool = True) -> MissionItem:
    if radius_m <= 0:
        raise InputError("fence circle radius must be > 0")
    cmd = (
        mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION
        if inclusion
        else mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION
    )
    return _global(cmd, lat, lon, 0.0, float(radius_m), frame=mavlink.MAV_FRAME_GLOBAL)


def rally_point(lat: float, lon: float, alt_m: float) -> MissionItem:
    return _global(mavlink.MAV_CMD_NAV_RALLY_POINT, lat, lon, alt_m)


@dataclass(frozen=True)
class Mission:
    """Items of one mission type (mission, fence or rally), plus the planned home."""

    items: tuple[MissionItem, ...]
    mission_type: int = mavlink.MAV_MISSION_TYPE_MISSION
    home: tuple[float, float, float] | None = None  # lat, lon, alt_m (AMSL)
    meta: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "items", tuple(self.items))
        if self.mission_type not in MISSION_TYPE_NAME:
            raise InputError(f"unknown mission type {self.mission_type}")
        if len(self.items) > MAX_ITEMS:
            raise InputError(
                f"{MISSION_TYPE_NAME[self.mission_type]} of {len(self.items)} items: MAVLink carries "
                f"at most {MAX_ITEMS}"
            )
        kind = self.type_name
        for i, item in enumerate(self.items):
            if kind == "fence" and item.command not in FENCE_COMMANDS:
                raise InputError(f"fence item {i}: {item.name} is not a fence command")
            if kind == "rally" and item.command not in RALLY_COMMANDS:
                raise InputError(f"rally item {i}: {item.name} is not a rally point")
            if kind == "mission" and item.command in FENCE_COMMANDS | RALLY_COMMANDS:
                raise InputError(f"mission item {i}: {item.name} belongs in a fence or rally upload")
            if item.command == mavlink.MAV_CMD_DO_JUMP and not 0 <= item.param1 < len(self.items):
                raise InputError(
                    f"mission item {i}: DO_JUMP to item {int(item.param1)}, "
                    f"but the mission has {len(self.items)} items"
                )
        if kind == "fence":
            self._check_polygons()

    def _check_polygons(self) -> None:
        i = 0
        while i < len(self.items):
            item = self.items[i]
            if item.command in (
                mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
                mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
            ):
                n = int(item.param1)
                group = self.items[i : i + n]
                if len(group) != n or any(g.command != item.command or int(g.param1) != n for g in group):
                    raise InputError(
                        f"fence item {i}: polygon of {n} vertices is not followed by "
                        f"{n - 1} more vertices of the same polygon"
                    )
                i += n
            else:
                i += 1

    @property
    def planned_home(self) -> tuple[float, float, float]:
        """``home``, else the first positioned item at altitude 0, else (0, 0, 0)."""
        if self.home is not None:
            return self.home
        first = next((i for i in self.items if i.has_position), None)
        return (first.lat_deg, first.lon_deg, 0.0) if first else (0.0, 0.0, 0.0)

    @property
    def type_name(self) -> str:
        return MISSION_TYPE_NAME[self.mission_type]

    def __len__(self) -> int:
        return len(self.items)

    def with_items(self, items) -> Mission:
        return replace(self, items=tuple(items))


def mission_type_from_name(name: str) -> int:
    try:
        return MISSION_TYPES[name]
    except KeyError:
        raise InputError(f"mission type {name!r}: expected one of {', '.join(MISSION_TYPES)}") from None
