"""The state both flight models move, and the goal the autopilot gives them.

Positions are true, in the map frame (ENU metres); headings are compass degrees
(0 north, clockwise), as MAVLink's yaw. A goal is one of ``GoalKind``.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from planning.geo import wrap_deg


class GoalKind(enum.StrEnum):
    """What the autopilot asks of the flight model this step."""

    IDLE = "idle"  # on the ground
    GOTO = "goto"  # fly to target_m
    HOVER = "hover"  # hold target_m (a plane circles it)
    LOITER = "loiter"  # circle target_m at radius_m
    LAND = "land"  # descend onto the surface at target_m's x, y
    TAKEOFF = "takeoff"  # climb to target_m's z


@dataclass(frozen=True)
class Goal:
    kind: GoalKind
    target_m: tuple[float, float, float] | None = None
    speed_m_s: float | None = None
    radius_m: float = 0.0
    yaw_deg: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", GoalKind(self.kind))  # an unknown kind raises


@dataclass
class Kinematics:
    position_m: np.ndarray
    velocity_m_s: np.ndarray = field(default_factory=lambda: np.zeros(3))
    heading_deg: float = 0.0
    on_ground: bool = True
    crashed: str | None = None
    distance_m: float = 0.0
    turn_rate_deg_s: float = 0.0

    @property
    def ground_speed_m_s(self) -> float:
        return float(math.hypot(self.velocity_m_s[0], self.velocity_m_s[1]))


def bearing_deg(dx: float, dy: float) -> float:
    """Compass bearing of an ENU offset."""
    return math.degrees(math.atan2(dx, dy)) % 360


def turn_towards(heading_deg: float, target_deg: float, max_step_deg: float) -> float:
    d = wrap_deg(target_deg - heading_deg)
    return (heading_deg + max(-max_step_deg, min(max_step_deg, d))) % 360


def approach_speed(distance_m: float, v_max: float, accel: float, gain: float = 1.0) -> float:
    """The fastest speed from which the vehicle can still stop at the target."""
    return min(v_max, math.sqrt(2 * accel * max(distance_m, 0.0)), gain * distance_m)
