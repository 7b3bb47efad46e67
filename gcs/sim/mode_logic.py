"""What the simulated autopilot flies in each flight mode: the mode, the targets the GCS set
(guided, land, take-off), the RTL's phases, the stored mission's runner, and from them the
flight model's goal for each physics step.

Its own object because it is what changes when a mode's semantics change (ArduCopter's
take-off in GUIDED, PX4's hold after TAKEOFF, ArduPilot's pilot modes sinking on a resting
throttle), apart from the link, the physics and the payloads of ``SimVehicle``.
"""

from __future__ import annotations

import enum
from collections.abc import Callable

import numpy as np

from gcs import flight_modes as fm
from gcs.conventions import Conventions
from gcs.mavlink import mavlink
from gcs.sim.config import SimConfig
from gcs.sim.estimate import Estimate
from gcs.sim.kinematics import Goal, GoalKind, Kinematics
from gcs.sim.mission_runner import MissionRunner
from gcs.sim.mission_server import MissionStore
from missions.autopilot import Autopilot
from missions.items import MissionItem

M = mavlink
COPTER_TAKEOFF_MODE_ALT_M = 2.5  # PX4's TAKEOFF mode entered with no altitude given (copter)


class RtlPhase(enum.StrEnum):
    """A copter's return to launch: up to the RTL altitude, across, down."""

    CLIMB = "climb"
    RETURN = "return"
    LAND = "land"


class ModeLogic:
    """The mode and its targets. ``say`` reports a mode change as the autopilot's text;
    ``resolve`` and ``do_item`` run a mission item's position and its DO command;
    ``sim_time_s`` is the vehicle's clock."""

    def __init__(
        self,
        autopilot: Autopilot,
        mav_type: int,
        is_plane: bool,
        config: SimConfig,
        estimate: Estimate,
        kin: Kinematics,
        missions: MissionStore,
        say: Callable[[int, str], None],
        resolve: Callable[[MissionItem], np.ndarray | None],
        do_item: Callable[[int, MissionItem], None],
        sim_time_s: Callable[[], float],
    ) -> None:
        self.autopilot, self.mav_type, self.is_plane, self.config = autopilot, mav_type, is_plane, config
        self.estimate, self.kin, self.missions = estimate, kin, missions
        self.say, self.resolve, self.do_item, self.sim_time_s = say, resolve, do_item, sim_time_s
        initial = "LOITER" if autopilot == Autopilot.PX4 else ("MANUAL" if is_plane else "STABILIZE")
        self.mode = fm.mode_named(autopilot, mav_type, initial)
        home = estimate.home_m
        self.rtl_altitude_m = config.rtl_altitude_m  # RTL_ALT, settable as a parameter
        self.hold_point: np.ndarray = home.copy()
        self.pilot_on_sticks = False  # an RC mode switch puts one there
        self.guided_target: np.ndarray | None = None
        self.guided_speed: float | None = None
        self.guided_yaw_deg: float | None = None  # compass heading (map) a guided target asks for
        self.land_target: np.ndarray | None = None
        self.takeoff_alt_m: float | None = None
        self.rtl_phase = RtlPhase.CLIMB
        self.rtl_alt_m = home[2] + config.rtl_altitude_m
        self.runner: MissionRunner | None = None
        self.speed_override: float | None = None

    @property
    def first_item(self) -> int:
        return Conventions.of(self.autopilot).first_item

    def standard(self, behaviour: str) -> str:
        """This autopilot's name for a standard behaviour (RTL, HOLD, AUTO, ...)."""
        return fm.standard_mode_name(self.autopilot, self.mav_type, behaviour)

    # --- switching -------------------------------------------------------------------------
    def set_mode(self, name: str, why: str, armed: bool, keep_land_target: bool = False) -> tuple[int, str]:
        """Switch as the autopilot does: AUTO only with a mission; a new RTL climbs first;
        leaving GUIDED drops its target. ``keep_land_target``: the switch is a land-at."""
        mode = fm.mode_named(self.autopilot, self.mav_type, name)
        if mode.behaviour == fm.AUTO:
            if len(self.missions.missions[0]) <= self.first_item:
                return M.MAV_RESULT_FAILED, "Mode change failed: no mission"
            if self.runner is None or self.runner.finished or self.mode.behaviour != fm.AUTO:
                self.new_runner(None)
        self.mode = mode
        k = self.kin
        self.hold_point = k.position_m.copy()
        if mode.behaviour == fm.RTL:
            self.rtl_phase = RtlPhase.CLIMB
            self.rtl_alt_m = max(self.estimate.home_m[2] + self.rtl_altitude_m, k.position_m[2])
        if mode.behaviour == fm.LAND and not keep_land_target:
            self.land_target = None
        if mode.behaviour != fm.GUIDED:
            self.guided_target, self.guided_yaw_deg = None, None
        if mode.behaviour == fm.TAKEOFF and self.takeoff_alt_m is None and armed:
            climb = self.rtl_altitude_m if self.is_plane else COPTER_TAKEOFF_MODE_ALT_M
            self.takeoff_alt_m = self.estimate.home_m[2] + climb
        self.say(M.MAV_SEVERITY_INFO, f"Mode {mode.name} ({why})")
        return M.MAV_RESULT_ACCEPTED, ""

    def new_runner(self, start_seq: int | None) -> None:
        self.runner = MissionRunner(
            list(self.missions.missions[0]),
            self.first_item,
            self.resolve,
            self.do_item,
            lambda text: self.say(M.MAV_SEVERITY_WARNING, text),
            self.is_plane,
            start_seq,
            self.config.plane.airspeed_m_s,
        )
        self.runner.start(self.kin, self.sim_time_s())

    def mission_changed(self, mission_type: int, armed: bool) -> None:
        """A new mission replaces the one being flown at the same item, or the runner."""
        if mission_type == 0 and self.runner is not None:
            if self.mode.behaviour == fm.AUTO and armed:
                self.new_runner(self.runner.current_seq)
            else:
                self.runner = None

    def guide_to(self, target_m: np.ndarray, speed_m_s: float | None = None, yaw_deg: float | None = None):
        self.guided_target, self.guided_speed, self.guided_yaw_deg = target_m, speed_m_s, yaw_deg

    def armed(self) -> None:
        self.hold_point = self.kin.position_m.copy()

    def disarmed(self) -> None:
        self.takeoff_alt_m = None
        self.guided_target = None

    # --- each step -------------------------------------------------------------------------
    def goal(self, now_s: float) -> Goal:
        k, b = self.kin, self.mode.behaviour
        if b == fm.AUTO and self.runner is not None:
            goal = self.runner.goal(k, now_s)
            if k.on_ground and goal.kind == GoalKind.GOTO and not self.is_plane:
                # climb first when a mission starts on the ground without a take-off item
                return Goal(GoalKind.TAKEOFF, (k.position_m[0], k.position_m[1], goal.target_m[2]))
            return self._with_speed(goal)
        if b in (fm.GUIDED, fm.TAKEOFF):
            if self.takeoff_alt_m is not None:
                return Goal(GoalKind.TAKEOFF, (k.position_m[0], k.position_m[1], self.takeoff_alt_m))
            if self.guided_target is not None:
                target = tuple(self.guided_target)
                return Goal(GoalKind.HOVER, target, speed_m_s=self.guided_speed, yaw_deg=self.guided_yaw_deg)
            return Goal(GoalKind.IDLE) if k.on_ground else Goal(GoalKind.HOVER, tuple(self.hold_point))
        if b == fm.LAND:
            where = self.land_target if self.land_target is not None else k.position_m
            return Goal(GoalKind.LAND, tuple(where))
        if b == fm.RTL:
            return self._rtl_goal()
        if k.on_ground:
            return Goal(GoalKind.IDLE)
        if self._sinking_on_the_sticks():
            return Goal(GoalKind.LAND, tuple(k.position_m))
        return Goal(GoalKind.HOVER, tuple(self.hold_point), radius_m=self.config.plane.loiter_radius_m)

    def after_step(self, goal: Goal, arrived: bool, now_s: float, on_reached: Callable[[int], None]) -> None:
        """Advance the mission, the RTL's phase or the take-off after a physics step."""
        k, b = self.kin, self.mode.behaviour
        if b == fm.AUTO and self.runner is not None:
            seq = self.runner.update(k, arrived, now_s, self.config.physics_step_s)
            if seq is not None:
                on_reached(seq)
            if self.runner.wants_rtl:
                self.runner.wants_rtl = False
                self.set_mode(self.standard(fm.RTL), "mission RTL", armed=True)
        elif b == fm.RTL and not self.is_plane:
            if self.rtl_phase == RtlPhase.CLIMB and arrived:
                self.rtl_phase = RtlPhase.RETURN
            elif self.rtl_phase == RtlPhase.RETURN and arrived:
                self.rtl_phase = RtlPhase.LAND
        elif goal.kind == GoalKind.TAKEOFF and arrived:
            self.takeoff_alt_m = None
            self.hold_point = k.position_m.copy()
            if b == fm.TAKEOFF:  # PX4 and ArduPlane hold after their take-off mode
                self.set_mode(self.standard(fm.HOLD), "take-off done", armed=True)

    @property
    def landing(self) -> bool:
        """Coming down on purpose: LAND, or an RTL's last phase."""
        b = self.mode.behaviour
        return b == fm.LAND or (b == fm.RTL and self.rtl_phase == RtlPhase.LAND)

    def _sinking_on_the_sticks(self) -> bool:
        """An ArduCopter pilot mode with the throttle stick at its minimum (SITL's RC3 at
        rest, ``SimConfig.throttle_stick_low``) descends and lands."""
        return (
            self.config.throttle_stick_low
            and not self.pilot_on_sticks
            and self.autopilot == Autopilot.ARDUPILOT
            and not self.is_plane
            and self.mode.name in fm.ARDUCOPTER_PILOT_MODES
        )

    def _with_speed(self, goal: Goal) -> Goal:
        if self.speed_override is None or goal.kind not in (GoalKind.GOTO, GoalKind.HOVER):
            return goal
        return Goal(goal.kind, goal.target_m, self.speed_override, goal.radius_m, goal.yaw_deg)

    def _rtl_goal(self) -> Goal:
        k, home = self.kin, self.estimate.home_m
        if self.is_plane:
            return Goal(GoalKind.LOITER, (home[0], home[1], home[2] + self.rtl_altitude_m), radius_m=60.0)
        if self.rtl_phase == RtlPhase.CLIMB:
            return Goal(GoalKind.TAKEOFF, (k.position_m[0], k.position_m[1], self.rtl_alt_m))
        if self.rtl_phase == RtlPhase.RETURN:
            return Goal(GoalKind.GOTO, (home[0], home[1], self.rtl_alt_m))
        return Goal(GoalKind.LAND, (home[0], home[1], home[2]))
