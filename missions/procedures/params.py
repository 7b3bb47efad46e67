"""What a perch-and-stare procedure may be tuned by: heights, margins, tolerances, timeouts."""

from __future__ import annotations

from dataclasses import dataclass

from planning.errors import InputError


@dataclass(frozen=True)
class ProcedureParams:
    scan_height_m: float = 15.0  # above the perch roof; the LiDAR reaches 30 m
    transit_margin_m: float = 10.0  # above the tallest roof near the route
    corridor_m: float = 30.0  # half-width of the route searched for tall roofs
    max_altitude_m: float = 400.0  # above home
    zone_side_m: float = 1.5
    max_perches: int = 3  # ranked perches tried before giving up
    rank_by_localization: bool = True  # perches the map predicts not to localize go last
    # a scan that does not localize is followed by one after turning this far in the hover,
    # the two merged: the fan's strip turns with the vehicle and sees what the first missed
    # (0: no second look)
    second_look_deg: float = 90.0
    turn_timeout_s: float = 30.0  # for the turn; a vehicle that does not turn gets one look
    recheck_heights_m: tuple[float, ...] = (9.0,)  # above the roof, scanned again on the way down
    zone_tolerance_m: float = 0.5  # a re-check may move the zone this far and still go on
    final_height_m: float = 3.0  # guided target above the zone before the landing command
    arrive_tolerance_m: float = 1.0
    link_timeout_s: float = 3.0
    min_battery_pct: float = 30.0  # pre-flight: not below this charge
    home_tolerance_m: float = 15.0  # pre-flight: a vehicle that knows its position is this close to home
    on_abort: str = "hold"  # hold | rtl
    takeoff_timeout_s: float = 60.0
    approach_timeout_s: float = 600.0
    scan_timeout_s: float = 60.0
    descent_timeout_s: float = 180.0
    approval_timeout_s: float = 600.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "recheck_heights_m", tuple(float(h) for h in self.recheck_heights_m))
        if self.on_abort not in ("hold", "rtl"):
            raise InputError(f"procedure on_abort must be hold or rtl, got {self.on_abort!r}")
        if not 3.0 <= self.scan_height_m <= 28.0:
            raise InputError(
                f"procedure scan_height_m {self.scan_height_m} must be within 3..28 m: the LiDAR reaches 30 m"
            )
        if not 0.0 <= self.second_look_deg < 360.0:
            raise InputError(
                f"procedure second_look_deg {self.second_look_deg} must be within 0..360 (0: none)"
            )
        if self.turn_timeout_s <= 0:
            raise InputError(f"procedure turn_timeout_s {self.turn_timeout_s} must be above 0 s")
        if not 0.0 <= self.min_battery_pct <= 100.0:
            raise InputError(f"procedure min_battery_pct {self.min_battery_pct} must be within 0..100")
        if not 0.0 < self.home_tolerance_m <= 1000.0:
            raise InputError(f"procedure home_tolerance_m {self.home_tolerance_m} must be within 0..1000 m")
        if self.max_perches < 1:
            raise InputError("procedure max_perches must be at least 1")
        for h in self.recheck_heights_m:
            if not self.final_height_m < h < self.scan_height_m:
                raise InputError(
                    f"procedure recheck height {h} m must lie between final_height_m and scan_height_m"
                )
