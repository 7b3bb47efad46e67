"""What the simulated vehicle's telemetry streams read: a frozen copy of its state, taken
when a message is built. The streams see the vehicle only through this, so what they
report cannot change what it does, and a new message needs a field here, in one place."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gcs import flight_modes as fm
from gcs.mavlink import mavlink
from gcs.sim.kinematics import Goal, GoalKind

M = mavlink


@dataclass(frozen=True)
class VehicleSnapshot:
    sim_time_s: float
    armed: bool
    mode: fm.FlightMode
    crashed: bool
    on_ground: bool
    landing: bool  # LAND, or an RTL coming down
    position_m: np.ndarray  # true, map frame (the streams report it through the estimate)
    velocity_m_s: np.ndarray
    heading_deg: float
    turn_rate_deg_s: float
    battery_used: float  # 0 full, 1 empty
    mission_seq: int  # MISSION_CURRENT's
    mission_items: int
    mission_state: int  # MISSION_STATE_*
    gimbal_pitch_deg: float
    gimbal_earth_yaw_deg: float
    photos_taken: int
    scans_taken: int
    target_m: np.ndarray | None = None  # where the autopilot flies to (map frame), if anywhere

    @property
    def boot_ms(self) -> int:
        """The vehicle's own clock, as an autopilot's time_boot_ms is: simulated time, which
        runs ``speedup`` times faster than the wall's (a GCS that waits in vehicle time
        waits as long for the simulator as for the real thing)."""
        return int(self.sim_time_s * 1000) & 0xFFFFFFFF

    @property
    def ground_speed_m_s(self) -> float:
        return float(np.hypot(self.velocity_m_s[0], self.velocity_m_s[1]))

    @property
    def in_auto(self) -> bool:
        return self.mode.behaviour == fm.AUTO

    @classmethod
    def of(cls, v) -> VehicleSnapshot:
        """The state of ``v`` (a ``SimVehicle``) now."""
        k, modes, runner = v.kin, v.modes, v.modes.runner
        items = len(v.missions.missions[0])
        seq = runner.current_seq if runner is not None else (modes.first_item if items else 0)
        if runner is None:
            state = M.MISSION_STATE_NO_MISSION if not items else M.MISSION_STATE_NOT_STARTED
        elif runner.finished:
            state = M.MISSION_STATE_COMPLETE
        elif modes.mode.behaviour == fm.AUTO:
            state = M.MISSION_STATE_ACTIVE
        else:
            state = M.MISSION_STATE_PAUSED
        return cls(
            sim_time_s=v.sim_time_s,
            armed=v.armed,
            mode=modes.mode,
            crashed=bool(k.crashed),
            on_ground=k.on_ground,
            landing=modes.landing,
            position_m=k.position_m.copy(),
            velocity_m_s=k.velocity_m_s.copy(),
            heading_deg=k.heading_deg,
            turn_rate_deg_s=k.turn_rate_deg_s,
            battery_used=v.battery_used,
            mission_seq=seq,
            mission_items=items,
            mission_state=state,
            gimbal_pitch_deg=v.gimbal.pitch_deg,
            gimbal_earth_yaw_deg=v.gimbal.earth_yaw_deg(k.heading_deg),
            photos_taken=v.photos.taken,
            scans_taken=v.lidar.count,
            target_m=_target_of(v.goal),
        )


def _target_of(goal: Goal) -> np.ndarray | None:
    """The goal's point, where the vehicle navigates to one (not idle on the ground)."""
    if goal.target_m is None or goal.kind == GoalKind.IDLE:
        return None
    return np.asarray(goal.target_m, float).copy()
