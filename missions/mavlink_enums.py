"""MAVLink enum values for missions, from pymavlink's generated common dialect.

``missions`` sits below ``gcs`` and does not talk to vehicles, but it speaks the same
numbers: commands, frames, mission types.
"""

from pymavlink.dialects.v20 import common as mavlink

MAV_CMD = {v.name: k for k, v in mavlink.enums["MAV_CMD"].items()}
CMD_NAME = {k: v.name for k, v in mavlink.enums["MAV_CMD"].items()}
FRAME_NAME = {k: v.name for k, v in mavlink.enums["MAV_FRAME"].items()}

GLOBAL_FRAMES = {
    mavlink.MAV_FRAME_GLOBAL,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
    mavlink.MAV_FRAME_GLOBAL_INT,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
}

MISSION_TYPES = {
    "mission": mavlink.MAV_MISSION_TYPE_MISSION,
    "fence": mavlink.MAV_MISSION_TYPE_FENCE,
    "rally": mavlink.MAV_MISSION_TYPE_RALLY,
}
MISSION_TYPE_NAME = {v: k for k, v in MISSION_TYPES.items()}

FENCE_COMMANDS = {
    mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
    mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
    mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION,
    mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION,
    mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT,
}
RALLY_COMMANDS = {mavlink.MAV_CMD_NAV_RALLY_POINT}
# commands whose params 5-7 are a position (latitude, longitude, altitude in a global frame)
POSITIONAL_COMMANDS = (
    {
        mavlink.MAV_CMD_NAV_WAYPOINT,
        mavlink.MAV_CMD_NAV_TAKEOFF,
        mavlink.MAV_CMD_NAV_LAND,
        mavlink.MAV_CMD_NAV_LOITER_UNLIM,
        mavlink.MAV_CMD_NAV_LOITER_TURNS,
        mavlink.MAV_CMD_NAV_LOITER_TIME,
        mavlink.MAV_CMD_NAV_LOITER_TO_ALT,
        mavlink.MAV_CMD_DO_SET_ROI_LOCATION,
        mavlink.MAV_CMD_NAV_VTOL_TAKEOFF,
        mavlink.MAV_CMD_NAV_VTOL_LAND,
        mavlink.MAV_CMD_NAV_SPLINE_WAYPOINT,
    }
    | FENCE_COMMANDS
    | RALLY_COMMANDS
)
