"""Which mission commands have a position, and so a frame the vehicle keeps.

A mission item carries a frame whatever its command, but only a command whose params
5-7 are a position (latitude, longitude, altitude, or local x, y, z) has a frame that
means anything. For the rest (RTL, the DO_ and CONDITION_ commands, delays, camera
triggers) the autopilot ignores the frame it is sent and stores its own, so a verified
upload compares their command and parameters but not their frame. Mission Planner writes
such items in frame 3, QGroundControl in frame 2 (MAV_FRAME_MISSION); both are the same
mission.

What each autopilot returns on download for a command without a position:

| autopilot | frame returned | checked against |
| --- | --- | --- |
| ArduPilot 4.0 and since | 0 (GLOBAL, AP_Mission's default) | ArduCopter, ArduPlane 4.0.7 SITL |
| PX4 | 2 (MAV_FRAME_MISSION) | PX4's conventions only; no PX4 SITL here |

(The SITL tests upload `.waypoints` as Mission Planner writes them and `.plan` as QGC does.)

A command not named below is taken as positioned: its frame is compared, which errs on
the side of refusing a mission that may not be what was sent.
"""

from __future__ import annotations

from gcs.mavlink import mavlink

M = mavlink

# MAV_CMD whose params 5-7 are a position (MAVLink's common.xml), the frame meaningful
POSITIONED = frozenset(
    {
        M.MAV_CMD_NAV_WAYPOINT,
        M.MAV_CMD_NAV_LOITER_UNLIM,
        M.MAV_CMD_NAV_LOITER_TURNS,
        M.MAV_CMD_NAV_LOITER_TIME,
        M.MAV_CMD_NAV_LAND,
        M.MAV_CMD_NAV_TAKEOFF,
        M.MAV_CMD_NAV_LAND_LOCAL,
        M.MAV_CMD_NAV_TAKEOFF_LOCAL,
        M.MAV_CMD_NAV_FOLLOW,
        M.MAV_CMD_NAV_CONTINUE_AND_CHANGE_ALT,
        M.MAV_CMD_NAV_LOITER_TO_ALT,
        M.MAV_CMD_NAV_SPLINE_WAYPOINT,
        M.MAV_CMD_NAV_VTOL_TAKEOFF,
        M.MAV_CMD_NAV_VTOL_LAND,
        M.MAV_CMD_NAV_PAYLOAD_PLACE,
        M.MAV_CMD_DO_SET_HOME,
        M.MAV_CMD_DO_LAND_START,
        M.MAV_CMD_DO_REPOSITION,
        M.MAV_CMD_DO_SET_ROI,
        M.MAV_CMD_DO_SET_ROI_LOCATION,
        M.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
        M.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
        M.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION,
        M.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION,
        M.MAV_CMD_NAV_FENCE_RETURN_POINT,
        M.MAV_CMD_NAV_RALLY_POINT,
    }
)

# commands a mission file commonly holds whose frame the autopilot ignores (for the docs
# and the tests; ``has_position`` is the rule, this is not a second one)
WITHOUT_POSITION_EXAMPLES = (
    M.MAV_CMD_NAV_RETURN_TO_LAUNCH,
    M.MAV_CMD_NAV_DELAY,
    M.MAV_CMD_DO_JUMP,
    M.MAV_CMD_DO_CHANGE_SPEED,
    M.MAV_CMD_DO_SET_SERVO,
    M.MAV_CMD_DO_SET_CAM_TRIGG_DIST,
    M.MAV_CMD_DO_DIGICAM_CONTROL,
    M.MAV_CMD_DO_MOUNT_CONTROL,
    M.MAV_CMD_CONDITION_DELAY,
    M.MAV_CMD_CONDITION_YAW,
)


def has_position(command: int) -> bool:
    """Whether ``command``'s frame means anything to the vehicle."""
    return int(command) in POSITIONED
