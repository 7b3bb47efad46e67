"""Flying a stored mission as an autopilot does: NAV items one at a time, DO items as
they come, DO_JUMP loops, MISSION_CURRENT and MISSION_ITEM_REACHED.

With ArduPilot conventions item 0 is home and flight starts at 1; PX4 starts at 0. DO
items between two NAV items run as soon as the first NAV item is done (ArduPilot runs
them alongside the next NAV item; for a simulator the difference is a few metres).
DO_JUMP jumps ``repeat`` times (-1: forever) and then falls through, as ArduPilot's
counter does. An unsupported command is skipped with a warning, as ArduPilot skips one.
A copter's loiter with a radius flies the circle; without one it holds the point.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from gcs.mavlink import mavlink
from gcs.sim.kinematics import Goal, GoalKind, Kinematics
from missions.items import MissionItem

M = mavlink
NAV_COMMANDS = {
    M.MAV_CMD_NAV_WAYPOINT,
    M.MAV_CMD_NAV_TAKEOFF,
    M.MAV_CMD_NAV_LOITER_UNLIM,
    M.MAV_CMD_NAV_LOITER_TIME,
    M.MAV_CMD_NAV_LOITER_TURNS,
    M.MAV_CMD_NAV_LAND,
    M.MAV_CMD_NAV_RETURN_TO_LAUNCH,
    M.MAV_CMD_NAV_LOITER_TO_ALT,
}
COPTER_CIRCLE_SPEED_M_S = 4.0
MAX_DO_ITEMS_PER_STEP = 1000  # a DO_JUMP loop with no NAV item in it must not hang the vehicle


@dataclass
class _Active:
    seq: int
    goal: Goal
    hold_s: float = 0.0  # time to stay once there (loiter time, waypoint hold)
    arrived_at_s: float | None = None


class MissionRunner:
    def __init__(
        self,
        items: list[MissionItem],
        first_seq: int,
        resolve: Callable[[MissionItem], np.ndarray | None],
        do_action: Callable[[int, MissionItem], None],
        warn: Callable[[str], None],
        is_plane: bool,
        start_seq: int | None = None,
        plane_airspeed_m_s: float = 16.0,
    ) -> None:
        self.items, self.resolve, self.do_action, self.warn = items, resolve, do_action, warn
        self.is_plane = is_plane
        self.circle_speed_m_s = plane_airspeed_m_s if is_plane else COPTER_CIRCLE_SPEED_M_S
        self.first_seq = first_seq
        self.jumps_done: dict[int, int] = {}
        self.reached: list[int] = []
        self.finished = False
        self.wants_rtl = False
        self.active: _Active | None = None
        self.index = max(first_seq, start_seq if start_seq is not None else first_seq)

    @property
    def current_seq(self) -> int:
        return self.active.seq if self.active is not None else min(self.index, max(len(self.items) - 1, 0))

    def start(self, kin: Kinematics, now_s: float) -> None:
        self._next_nav(kin, now_s)

    def goal(self, kin: Kinematics, now_s: float) -> Goal:
        a = self.active
        if a is None:  # done: hold where it is, or stay down if it ended on the ground
            return Goal(GoalKind.IDLE) if kin.on_ground else Goal(GoalKind.HOVER, tuple(kin.position_m))
        if a.goal.kind == GoalKind.LOITER and not self.is_plane and a.goal.radius_m > 0:
            return self._copter_circle(a, now_s)
        return a.goal

    def update(self, kin: Kinematics, arrived: bool, now_s: float, dt: float) -> int | None:
        """Advance after a model step; returns the seq reached, if one was."""
        a = self.active
        if a is None or self.finished:
            return None
        kind = a.goal.kind
        if kind == GoalKind.LAND:
            done = kin.on_ground
        elif kind == GoalKind.LOITER:
            if a.arrived_at_s is None and self._near(kin, a.goal):
                a.arrived_at_s = now_s
            done = (
                a.arrived_at_s is not None and math.isfinite(a.hold_s) and now_s - a.arrived_at_s >= a.hold_s
            )
        else:
            if arrived and a.arrived_at_s is None:
                a.arrived_at_s = now_s
            done = a.arrived_at_s is not None and now_s - a.arrived_at_s >= a.hold_s
        if not done:
            return None
        self.reached.append(a.seq)
        self.index = a.seq + 1
        self.active = None
        self._next_nav(kin, now_s)
        return a.seq

    def _near(self, kin: Kinematics, goal: Goal) -> bool:
        c = np.asarray(goal.target_m)
        d = math.hypot(kin.position_m[0] - c[0], kin.position_m[1] - c[1])
        return abs(d - goal.radius_m) < (max(10.0, 0.3 * goal.radius_m) if self.is_plane else 2.0)

    def _copter_circle(self, a: _Active, now_s: float) -> Goal:
        """A target running round the circle (clockwise from north) once the copter is on it."""
        c, r = np.asarray(a.goal.target_m, float), a.goal.radius_m
        if a.arrived_at_s is None:
            return Goal(GoalKind.GOTO, (c[0], c[1] + r, c[2]))
        angle = (now_s - a.arrived_at_s) * COPTER_CIRCLE_SPEED_M_S / r
        return Goal(GoalKind.GOTO, (c[0] + r * math.sin(angle), c[1] + r * math.cos(angle), c[2]))

    def _next_nav(self, kin: Kinematics, now_s: float) -> None:
        for _ in range(MAX_DO_ITEMS_PER_STEP):
            if self.index >= len(self.items):
                self.finished = True
                return
            item = self.items[self.index]
            if item.command in NAV_COMMANDS:
                active = self._activate(self.index, item, kin)
                if active is not None:
                    self.active = active
                    return
                self.index += 1
                continue
            if item.command == M.MAV_CMD_DO_JUMP:
                target, repeat = int(item.param1), int(item.param2)
                done = self.jumps_done.get(self.index, 0)
                if (repeat < 0 or done < repeat) and 0 <= target < len(self.items):
                    self.jumps_done[self.index] = done + 1
                    self.index = target
                    continue
            else:
                self.do_action(self.index, item)
            self.index += 1
        self.warn("mission: too many DO items without a NAV item; holding")
        self.finished = True

    def _activate(self, seq: int, item: MissionItem, kin: Kinematics) -> _Active | None:
        cmd = item.command
        if cmd == M.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            self.wants_rtl = True
            self.finished = True
            return None
        target = self.resolve(item)
        here = kin.position_m
        if target is None:
            target = np.array([here[0], here[1], here[2]])
        if cmd == M.MAV_CMD_NAV_TAKEOFF:
            return _Active(seq, Goal(GoalKind.TAKEOFF, (here[0], here[1], float(target[2]))))
        if cmd == M.MAV_CMD_NAV_LAND:
            return _Active(seq, Goal(GoalKind.LAND, tuple(target)))
        if cmd == M.MAV_CMD_NAV_WAYPOINT:
            return _Active(
                seq,
                Goal(GoalKind.GOTO, tuple(target), radius_m=max(item.param2, 0.0)),
                hold_s=max(item.param1, 0.0),
            )
        radius = abs(item.param3) if cmd != M.MAV_CMD_NAV_LOITER_TO_ALT else abs(item.param2)
        if cmd == M.MAV_CMD_NAV_LOITER_UNLIM:
            hold = math.inf
        elif cmd == M.MAV_CMD_NAV_LOITER_TIME:
            hold = max(item.param1, 0.0)
        elif cmd == M.MAV_CMD_NAV_LOITER_TURNS:
            r = radius or (50.0 if self.is_plane else 0.0)
            hold = max(item.param1, 0.0) * 2 * math.pi * r / self.circle_speed_m_s if r else 0.0
        else:  # LOITER_TO_ALT: done at the altitude
            hold = 0.0
        kind = GoalKind.LOITER if (self.is_plane or radius > 0) else GoalKind.HOVER
        if kind == GoalKind.HOVER:
            return _Active(seq, Goal(GoalKind.GOTO, tuple(target)), hold_s=hold)
        return _Active(seq, Goal(GoalKind.LOITER, tuple(target), radius_m=radius), hold_s=hold)
