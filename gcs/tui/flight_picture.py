"""The lines of the flight picture a terminal can hold, as QGroundControl's fly view and
MAVProxy's console give them: attitude, GPS fix, satellites and HDOP, the EKF's health
flags, ground speed and climb, distance from home, link quality and mission progress.

Pure functions of a ``VehicleState``, so a panel, a summary and a test read the same text.
"""

from __future__ import annotations

import math

from gcs.mavlink import mavlink

# the EKF flags an operator must see missing: attitude, horizontal and vertical position
EKF_NEEDED = (
    (mavlink.ESTIMATOR_ATTITUDE, "att"),
    (mavlink.ESTIMATOR_VELOCITY_HORIZ, "vel"),
    (mavlink.ESTIMATOR_POS_HORIZ_ABS, "pos"),
    (mavlink.ESTIMATOR_POS_VERT_ABS, "alt"),
    (mavlink.ESTIMATOR_POS_HORIZ_REL, "rel"),
)
EARTH_RADIUS_M = 6_371_000.0


def number(v, fmt: str = ".1f", unit: str = "") -> str:
    """``v`` formatted, or '-' where it is not known yet (NaN)."""
    return f"{v:{fmt}}{unit}" if isinstance(v, float | int) and math.isfinite(v) else "-"


def ekf_text(flags: int) -> str:
    """'ok', or which of the needed estimates the EKF lacks ('-' before any report)."""
    if flags < 0:
        return "-"
    missing = [name for bit, name in EKF_NEEDED if not flags & bit]
    if flags & mavlink.ESTIMATOR_GPS_GLITCH:
        missing.append("GPS glitch")
    return "ok" if not missing else "[b red]no " + ", ".join(missing) + "[/]"


def distance_m(a: tuple[float, float] | None, b: tuple[float, float]) -> float:
    """Great-circle distance between two (lat, lon) in degrees (nan without both)."""
    if a is None or not all(math.isfinite(v) for v in (*a, *b)):
        return math.nan
    la1, lo1, la2, lo2 = map(math.radians, (*a, *b))
    h = math.sin((la2 - la1) / 2) ** 2 + math.cos(la1) * math.cos(la2) * math.sin((lo2 - lo1) / 2) ** 2
    return 2 * EARTH_RADIUS_M * math.asin(math.sqrt(h))


TARGETED = ("auto", "guided", "rtl", "land")  # behaviours that fly to a point
NO_POSITION_FIX = ("", "NO_GPS", "NO_FIX", "2D_FIX")  # GPS_RAW_INT fixes that give no 3D position


def target_text(state) -> str:
    """Distance to the waypoint or guided target the autopilot reports ('-' with none)."""
    if state.behaviour not in TARGETED or not math.isfinite(state.target_distance_m):
        return "-"
    return f"{state.target_distance_m:.0f} m (alt {state.target_alt_error_m:+.1f} m)"


def nav_source_text(state) -> str:
    """The position source the EKF uses, as its flags and the GPS show it: GPS, relative
    only (GPS-denied: optical flow, vision, the procedure's own frame), or none."""
    flags = state.ekf_flags
    if flags < 0:
        return "-"
    gps_ok = state.gps_fix not in NO_POSITION_FIX
    if flags & mavlink.ESTIMATOR_POS_HORIZ_ABS and gps_ok:
        return "GPS"
    if flags & mavlink.ESTIMATOR_POS_HORIZ_ABS:
        return "absolute, not GPS (external navigation or beacons)"
    if flags & mavlink.ESTIMATOR_POS_HORIZ_REL:
        return "[yellow]relative only (GPS-denied: odometry)[/]"
    if flags & mavlink.ESTIMATOR_CONST_POS_MODE:
        return "[b red]none (the EKF holds a constant position)[/]"
    return "[b red]none[/]"


def flight_lines(state) -> list[str]:
    fix = state.gps_fix.replace("_", " ").lower() or "-"
    gps_bad = state.gps_fix in NO_POSITION_FIX
    fix = f"[b red]{fix}[/]" if gps_bad and state.gps_fix else fix
    home = distance_m(state.home_lat_lon_deg, (state.lat_deg, state.lon_deg))
    roll, pitch, yaw = (number(v, ".0f") for v in (state.roll_deg, state.pitch_deg, state.yaw_deg))
    sats = state.satellites if state.satellites >= 0 else "-"
    return [
        f"att roll {roll} pitch {pitch} yaw {yaw} deg",
        f"gps {fix} sats {sats} hdop {number(state.hdop)}  ekf {ekf_text(state.ekf_flags)}",
        f"speed {number(state.groundspeed_m_s)} m/s climb {number(state.climb_m_s)} m/s"
        f"  home {number(home, '.0f', ' m')}",
        f"target {target_text(state)}  source {nav_source_text(state)}",
    ]
