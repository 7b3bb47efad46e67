"""What a perch-and-stare procedure may be tuned by: heights, margins, tolerances, timeouts."""

from __future__ import annotations

import enum
from dataclasses import dataclass

from planning.errors import InputError
from planning.param_bounds import Bounded, within


class AbortAction(enum.StrEnum):
    """What the procedure commands when a run ends early (an abort, a lost link, an error)."""

    HOLD = "hold"  # stay where it is (BRAKE on ArduCopter, HOLD on PX4)
    RTL = "rtl"  # return to launch


@dataclass(frozen=True)
class ProcedureParams(Bounded):
    scan_height_m: float = within(15.0, 3, 28)  # above the perch roof; the LiDAR reaches 30 m
    transit_margin_m: float = within(10.0, 0, 500)  # above the tallest roof near the route
    corridor_m: float = within(30.0, 0, 2000)  # half-width of the route searched for tall roofs
    max_altitude_m: float = within(400.0, 5, 10000)  # above home
    zone_side_m: float = within(1.5, 0.3, 50)
    max_perches: int = within(3, 1, 100)  # ranked perches tried before giving up
    rank_by_localization: bool = True  # perches the map predicts not to localize go last
    # a scan that does not localize is followed by one after turning this far in the hover,
    # the two merged: the fan's strip turns with the vehicle and sees what the first missed
    # (0: no second look)
    second_look_deg: float = within(90.0, 0, 359.999)
    # for the turn; a vehicle that does not turn gets one look
    turn_timeout_s: float = within(30.0, 0.1, 3600)
    # above the roof, scanned again on the way down
    recheck_heights_m: tuple[float, ...] = within((9.0,), 0, 28)
    zone_tolerance_m: float = within(0.5, 0, 50)  # a re-check may move the zone this far and still go on
    final_height_m: float = within(3.0, 0.5, 28)  # guided target above the zone before the landing command
    arrive_tolerance_m: float = within(1.0, 0.05, 100)
    # hover this long (the vehicle's own clock) before each scan: ArduCopter's EKF shifted
    # its frame 0.2-0.6 m in the seconds after it arrived (SITL), and a scan taken at once
    # pinned the frame the vehicle would no longer fly in
    scan_settle_s: float = within(5.0, 0, 120)
    # over the zone, and still, before the landing command: ArduCopter's LAND holds the
    # horizontal position it starts from, so a landing begun 0.3 m off ends 0.3 m off (SITL)
    land_tolerance_m: float = within(0.1, 0.02, 5)
    link_timeout_s: float = within(3.0, 0.1, 600)
    min_battery_pct: float = within(30.0, 0, 100)  # pre-flight: not below this charge
    # pre-flight: a vehicle that knows its position is this close to home
    home_tolerance_m: float = within(15.0, 0.1, 1000)
    on_abort: AbortAction = AbortAction.HOLD
    # the autopilot's pre-arm checks settle in the seconds after boot (ArduCopter 4.0.7 SITL
    # refused once in CI with MAV_RESULT_FAILED): a refusal that may pass is asked again
    # for this long, the vehicle on the ground
    arm_timeout_s: float = within(30.0, 0, 3600)
    takeoff_timeout_s: float = within(60.0, 1, 86400)
    approach_timeout_s: float = within(600.0, 1, 86400)
    scan_timeout_s: float = within(60.0, 1, 86400)
    descent_timeout_s: float = within(180.0, 1, 86400)
    approval_timeout_s: float = within(600.0, 1, 86400)

    def __post_init__(self) -> None:
        object.__setattr__(self, "recheck_heights_m", tuple(float(h) for h in self.recheck_heights_m))
        super().__post_init__()
        try:
            object.__setattr__(self, "on_abort", AbortAction(self.on_abort))
        except ValueError:
            raise InputError(f"on_abort must be hold or rtl, got {self.on_abort!r}") from None
        for h in self.recheck_heights_m:
            if not self.final_height_m < h < self.scan_height_m:
                raise InputError(f"recheck height {h} m must lie between final_height_m and scan_height_m")
