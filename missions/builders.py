"""Coverage plans as fixed-wing missions (one per UAV), with their geofence.

Mission: takeoff to the loop's altitude; waypoints along the loop every
``waypoint_spacing_m`` (at least the turn radius: an autopilot's path follower flies
straight legs between them and turns at each) and at every photo position; at a photo
position the gimbal command - DO_GIMBAL_MANAGER_PITCHYAW (gimbal protocol v2, PX4 and
current ArduPilot) or DO_MOUNT_CONTROL for autopilots that need the v1 mount command -
then IMAGE_START_CAPTURE of one frame (camera protocol v2) or DO_DIGICAM_CONTROL (v1,
what ArduPilot before 4.4 takes); a DO_JUMP back to the loop's first waypoint for
continuous surveillance (``laps``; -1 repeats until the operator ends it); RTL.
Fence: the operating area (the coverage area grown by ``fence_margin_m``) as an inclusion
polygon, and round each hazard the exclusion circle the missions' legs keep out of
(``missions.hazard_fence``). Near a hazard, waypoints are added where a straight leg would
cut closer to it than the loop does.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import shapely

from missions import items as mi
from missions.hazard_fence import HazardCircle, closest_approach_m, hazard_circles
from missions.items import Mission
from missions.mavlink_enums import mavlink
from missions.payload_protocols import CameraProtocol, GimbalProtocol
from planning.coverage.hazard import horizontal_distance_m
from planning.coverage.plan import CoveragePlan, UavPlan
from planning.geo import LocalFrame

MIN_LEG_SAMPLES = 6  # loop samples (under a metre apart): legs are not split shorter

YAW_LOCK = int(getattr(mavlink, "GIMBAL_MANAGER_FLAGS_YAW_LOCK", 16))  # yaw in the earth frame


def gimbal_angles(view_dir: np.ndarray) -> tuple[float, float]:
    """(pitch deg, negative down; yaw deg clockwise from north) of a unit ENU direction."""
    e, n, u = (float(v) for v in view_dir)
    pitch = float(np.degrees(np.arcsin(np.clip(u, -1, 1))))
    yaw = float(np.degrees(np.arctan2(e, n)) % 360)
    return pitch, yaw


def uav_mission(
    uav: UavPlan,
    frame: LocalFrame,
    waypoint_spacing_m: float,
    gimbal: GimbalProtocol | str = GimbalProtocol.V2,
    laps: int = -1,
    home_m: tuple[float, float] | None = None,
    camera: CameraProtocol | str = CameraProtocol.V2,
    surface_m: np.ndarray | None = None,
    hazards_m=None,
) -> Mission:
    """``surface_m``: the surface points' positions (local m), needed by ``GimbalProtocol.ROI``;
    ``hazards_m``: legs are kept as far from these as the loop is."""
    gimbal = GimbalProtocol(gimbal)
    if gimbal is GimbalProtocol.ROI and surface_m is None:
        raise ValueError("a DO_SET_ROI gimbal needs the surface points the photos aim at")
    samples = uav.loop.samples_m
    step = np.linalg.norm(np.diff(samples, axis=0), axis=1)
    along = np.concatenate([[0.0], np.cumsum(step)])
    every = set(np.searchsorted(along, np.arange(0.0, along[-1], waypoint_spacing_m)).tolist())
    photo_at: dict[int, list] = {}
    for vp in uav.vantage_points:
        k = int(np.argmin(np.linalg.norm(samples - vp.position_m, axis=1)))
        photo_at.setdefault(k, []).append(vp)
    order = _hugging(sorted(every | set(photo_at)), samples, hazards_m)
    geo = frame.to_geodetic(samples)  # lat, lon, alt
    start = home_m if home_m is not None else samples[0, :2]
    lat0, lon0, _ = frame.to_geodetic(np.array([[start[0], start[1], 0.0]]))[0]
    items = [mi.takeoff(lat0, lon0, float(samples[order[0], 2]), pitch_deg=15.0)]
    first_loop_item = len(items)
    for k in order:
        lat, lon, _ = geo[k]
        items.append(mi.waypoint(lat, lon, float(samples[k, 2])))
        for vp in photo_at.get(k, []):
            pitch, yaw = gimbal_angles(vp.view_dir)
            if gimbal is GimbalProtocol.V1:
                items.append(mi.do_mount_control(pitch, 0.0, yaw))
            elif gimbal is GimbalProtocol.ROI:
                t_lat, t_lon, _ = frame.to_geodetic(surface_m[vp.target][None])[0]
                items.append(mi.do_set_roi(t_lat, t_lon, float(surface_m[vp.target][2])))
            else:
                items.append(mi.gimbal_pitch_yaw(pitch, yaw, YAW_LOCK))
            if CameraProtocol(camera) is CameraProtocol.V1:
                items.append(mi.do_digicam_control())
            else:
                items.append(mi.image_start_capture(0.0, 1))
    items.append(mi.do_jump(first_loop_item, laps))
    items.append(mi.return_to_launch())
    return Mission(tuple(items), home=(float(lat0), float(lon0), 0.0))


def _hugging(order: list[int], samples: np.ndarray, hazards_m) -> list[int]:
    """``order`` (loop sample indices, flown in turn and then back to the first) with more
    added where the straight leg between two would pass closer to a hazard than the loop
    between them does (by over a metre): an autopilot flies the legs, not the spline."""
    hazards = np.asarray(hazards_m if hazards_m is not None else [], float).reshape(-1, 3)
    if not len(hazards) or len(order) < 2:
        return order
    n = len(samples)
    gap = horizontal_distance_m(samples, hazards)

    def chord_m(a: int, b: int) -> float:
        leg = np.array([[samples[a % n, :2], samples[b % n, :2]]])
        return min(closest_approach_m(leg, h[:2]) for h in hazards)

    def split(a: int, b: int) -> list[int]:
        if b - a < MIN_LEG_SAMPLES or chord_m(a, b) >= gap[np.arange(a, b + 1) % n].min() - 1.0:
            return [a]
        m = (a + b) // 2
        return split(a, m) + split(m, b)

    ends = [*order, order[0] + n]
    out = [k for a, b in itertools.pairwise(ends) for k in split(a, b)]
    return [k % n for k in out]


def fence(area: shapely.Polygon, circles: list[HazardCircle], frame: LocalFrame, margin_m: float) -> Mission:
    ring = np.asarray(area.buffer(margin_m, join_style="mitre").exterior.coords)[:-1]
    geo = frame.to_geodetic(np.column_stack([ring, np.zeros(len(ring))]))
    out = [mi.fence_polygon_vertex(lat, lon, len(geo), inclusion=True) for lat, lon, _ in geo]
    for c in circles:
        lat, lon, _ = frame.to_geodetic(np.array([[*c.centre_m, 0.0]]))[0]
        out.append(mi.fence_circle(lat, lon, c.radius_m, inclusion=False))
    return Mission(tuple(out), mission_type=mavlink.MAV_MISSION_TYPE_FENCE)


@dataclass(frozen=True)
class CoverageMissions:
    """Per UAV {"mission", "fence"}, and what the fence could not hold, for the operator."""

    per_uav: list[dict[str, Mission]]
    fence_notes: list[str]


def coverage_missions(
    plan: CoveragePlan,
    frame: LocalFrame,
    area: shapely.Polygon,
    hazards_m,
    turn_radius_m: float,
    gimbal: GimbalProtocol | str = GimbalProtocol.V2,
    keep_out_m: float = 0.0,
    fence_margin_m: float = 60.0,
    laps: int = -1,
    camera: CameraProtocol | str = CameraProtocol.V2,
) -> CoverageMissions:
    """Each UAV's mission and the shared fence, ready for ``write_mission_file`` or upload.

    ``keep_out_m``: the keep-out the plan was made with (``hazard_keep_out_m``); a leg
    inside it raises ``NoSolutionError`` before anything is written."""
    spacing = max(2.0 * turn_radius_m, 20.0)
    missions = [
        uav_mission(
            u, frame, spacing, gimbal, laps, camera=camera, surface_m=plan.surface.xyz_m, hazards_m=hazards_m
        )
        for u in plan.uavs
    ]
    circles, notes = hazard_circles(missions, hazards_m, frame, keep_out_m)
    f = fence(area, circles, frame, fence_margin_m)
    return CoverageMissions([{"mission": m, "fence": f} for m in missions], notes)
