"""A multicopter: speed and acceleration limits, hover, landing onto whatever is below.

A position controller with a braking-distance speed limit (as ArduCopter's and PX4's
shape their velocity), the acceleration limited as a vector, climb and descent limited
separately, yaw at a limited rate towards travel, a given heading or the region of
interest. Landing descends fast high up and at the land speed for the last metres, as
ArduCopter's LAND_SPEED_HIGH and LAND_SPEED do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gcs.sim.kinematics import Goal, GoalKind, Kinematics, approach_speed, bearing_deg, turn_towards


@dataclass(frozen=True)
class CopterParams:
    max_speed_m_s: float = 8.0
    max_climb_m_s: float = 2.5
    max_descent_m_s: float = 1.5
    accel_m_s2: float = 2.5
    yaw_rate_deg_s: float = 90.0
    land_speed_m_s: float = 0.5
    land_slow_below_m: float = 8.0
    waypoint_radius_m: float = 1.0


class CopterModel:
    is_plane = False

    def __init__(self, params: CopterParams | None = None) -> None:
        self.params = params or CopterParams()

    def step(self, s: Kinematics, goal: Goal, dt: float, surface_m: float, face_deg: float | None) -> bool:
        """Advance ``s`` by ``dt``; True when the goal is reached (touched down, for land)."""
        p = self.params
        if goal.kind == GoalKind.IDLE or (
            s.on_ground and goal.kind not in (GoalKind.TAKEOFF, GoalKind.GOTO, GoalKind.HOVER)
        ):
            s.velocity_m_s[:] = 0.0
            return goal.kind in (GoalKind.IDLE, GoalKind.LAND)
        pos = s.position_m
        target = np.asarray(goal.target_m if goal.target_m is not None else pos, float)
        if goal.kind == GoalKind.LAND:
            target = np.array([target[0], target[1], surface_m - 1.0])
        elif goal.kind == GoalKind.TAKEOFF:
            target = np.array([pos[0], pos[1], target[2]])
        err = target - pos
        horiz = math.hypot(err[0], err[1])
        v_cap = min(goal.speed_m_s or p.max_speed_m_s, p.max_speed_m_s)
        v_h = approach_speed(horiz, v_cap, p.accel_m_s2)
        want = np.zeros(3)
        if horiz > 1e-6:
            want[:2] = err[:2] / horiz * v_h
        if goal.kind == GoalKind.LAND:
            height = pos[2] - surface_m
            want[2] = -(p.land_speed_m_s if height < p.land_slow_below_m else p.max_descent_m_s)
            if horiz > 0.5:  # centre over the spot before going down the last metres
                want[2] *= 0.3 if height < p.land_slow_below_m else 1.0
        else:
            limit = p.max_climb_m_s if err[2] > 0 else p.max_descent_m_s
            want[2] = math.copysign(approach_speed(abs(err[2]), limit, p.accel_m_s2), err[2])
        dv = want - s.velocity_m_s
        n = float(np.linalg.norm(dv))
        if n > p.accel_m_s2 * dt:
            dv *= p.accel_m_s2 * dt / n
        s.velocity_m_s += dv
        step = s.velocity_m_s * dt
        s.position_m = pos + step
        s.distance_m += float(np.linalg.norm(step))
        if s.on_ground and s.position_m[2] > surface_m + 0.05:
            s.on_ground = False
        heading = face_deg if face_deg is not None else goal.yaw_deg
        if heading is None and s.ground_speed_m_s > 1.0:
            heading = bearing_deg(s.velocity_m_s[0], s.velocity_m_s[1])
        if heading is not None:
            s.heading_deg = turn_towards(s.heading_deg, heading, p.yaw_rate_deg_s * dt)
        if goal.kind == GoalKind.LAND:
            return False  # the world decides when it touches down
        radius = goal.radius_m or p.waypoint_radius_m
        if goal.kind == GoalKind.TAKEOFF:
            return abs(err[2]) < 0.5
        return float(np.linalg.norm(err)) < radius and goal.kind == GoalKind.GOTO
