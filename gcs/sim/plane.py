"""A fixed-wing aircraft: constant airspeed, a minimum turn radius, climb and dive limits.

It cannot stop: holding means circling. Guidance is pursuit of the target bearing at the
turn rate V/R_min that the minimum radius allows; a waypoint is reached within its
acceptance radius, or once it has been passed (it lies behind and within a few turn
radii), as ArduPlane does, so a waypoint inside the turn circle cannot trap the aircraft
in orbit. Loiter circles track the circle with a cross-track correction. Take-off climbs
straight ahead; landing glides to the spot at the dive limit and rolls out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gcs.sim.kinematics import Goal, GoalKind, Kinematics, bearing_deg, turn_towards
from planning.geo import wrap_deg


@dataclass(frozen=True)
class PlaneParams:
    airspeed_m_s: float = 16.0
    min_turn_radius_m: float = 30.0
    max_climb_m_s: float = 4.0
    max_dive_m_s: float = 4.0
    accel_m_s2: float = 3.0
    waypoint_radius_m: float = 20.0
    loiter_radius_m: float = 50.0


class PlaneModel:
    is_plane = True

    def __init__(self, params: PlaneParams | None = None) -> None:
        self.params = params or PlaneParams()

    def step(self, s: Kinematics, goal: Goal, dt: float, surface_m: float, face_deg: float | None) -> bool:
        p = self.params
        pos = s.position_m
        speed = s.ground_speed_m_s
        if goal.kind == GoalKind.IDLE or (s.on_ground and goal.kind != GoalKind.TAKEOFF):
            speed = max(0.0, speed - p.accel_m_s2 * dt)  # roll out
            self._move(s, s.heading_deg, speed, 0.0, dt)
            return goal.kind == GoalKind.IDLE
        target = np.asarray(goal.target_m if goal.target_m is not None else pos, float)
        cruise = min(goal.speed_m_s or p.airspeed_m_s, p.airspeed_m_s * 1.5)
        speed = (
            min(cruise, speed + p.accel_m_s2 * dt)
            if speed < cruise
            else max(cruise, speed - p.accel_m_s2 * dt)
        )
        turn_rate = math.degrees(max(speed, 1.0) / p.min_turn_radius_m)
        dx, dy = target[0] - pos[0], target[1] - pos[1]
        dist = math.hypot(dx, dy)
        climb = 0.0
        if goal.kind == GoalKind.TAKEOFF:
            want = s.heading_deg
            climb = p.max_climb_m_s if speed > 0.7 * p.airspeed_m_s else 0.0
            done = pos[2] >= target[2] - 0.5
        elif goal.kind in (GoalKind.LOITER, GoalKind.HOVER):
            r = max(goal.radius_m or p.loiter_radius_m, p.min_turn_radius_m)
            want = self._circle_heading(dx, dy, dist, r)
            climb = self._climb(target[2] - pos[2], dt)
            done = False
        elif goal.kind == GoalKind.LAND:
            want = bearing_deg(dx, dy) if dist > 5 else s.heading_deg
            height = pos[2] - surface_m
            glide = height / max(dist / max(speed, 1.0), dt)  # sink so as to arrive at the spot
            climb = -min(p.max_dive_m_s, max(glide, 0.5 if dist < 30 else 0.0))
            done = False
        else:
            want = bearing_deg(dx, dy)
            climb = self._climb(target[2] - pos[2], dt)
            behind = abs(wrap_deg(bearing_deg(dx, dy) - s.heading_deg)) > 90
            radius = goal.radius_m or p.waypoint_radius_m
            done = dist < radius or (behind and dist < 3 * p.min_turn_radius_m)
        new_heading = turn_towards(s.heading_deg, want, turn_rate * dt)
        s.turn_rate_deg_s = wrap_deg(new_heading - s.heading_deg) / dt
        s.heading_deg = new_heading
        self._move(s, s.heading_deg, speed, climb, dt)
        if s.on_ground and s.position_m[2] > surface_m + 0.05:
            s.on_ground = False
        return done

    def _climb(self, dz: float, dt: float) -> float:
        p = self.params
        return max(-p.max_dive_m_s, min(p.max_climb_m_s, dz / max(dt, 1e-3), dz))

    def _circle_heading(self, dx: float, dy: float, dist: float, radius_m: float) -> float:
        """Clockwise circle: the tangent, turned in or out by the radial error."""
        if dist < 1e-6:
            return 0.0
        to_centre = bearing_deg(dx, dy)
        correction = max(-60.0, min(60.0, (dist - radius_m) / radius_m * 90.0))
        return (to_centre - 90.0 + correction) % 360

    @staticmethod
    def _move(s: Kinematics, heading_deg: float, speed: float, climb: float, dt: float) -> None:
        h = math.radians(heading_deg)
        s.velocity_m_s = np.array([speed * math.sin(h), speed * math.cos(h), climb])
        step = s.velocity_m_s * dt
        s.position_m = s.position_m + step
        s.distance_m += float(np.linalg.norm(step))
