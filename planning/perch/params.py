"""Perch-selection parameters; defaults are the thesis's table 3.1."""

from __future__ import annotations

from dataclasses import dataclass

from planning.param_bounds import Bounded, within


@dataclass(frozen=True)
class PerchParams(Bounded):
    """Thesis table 3.1 (UAV 1 x 1 x 0.5 m, camera 0.5 m up, range 50 m, d_s 1 m, d_e 1 m).

    ``roof_slope_max_deg`` is not in the table; 20 degrees matches the landing-zone limit
    of chapter 4. ``min_roof_area_m2`` of None means the UAV's footprint grown by the
    safety distance on every side.
    """

    uav_length_m: float = within(1.0, 0.05, 50)
    uav_width_m: float = within(1.0, 0.05, 50)
    uav_height_m: float = within(0.5, 0, 50)
    camera_height_m: float = within(0.5, 0, 50)
    camera_range_m: float = within(50.0, 0.1, 10000)
    safety_distance_m: float = within(1.0, 0, 100)
    edge_step_m: float = within(1.0, 0.01, 100)
    roof_slope_max_deg: float = within(20.0, 0, 90)
    min_roof_area_m2: float | None = within(None, 0, 1000000.0)
    foi_facing_min_deg: float = within(95.0, 90, 180)
    top_k: int = within(3, 1, 1000)
    corner_preference_m: float = within(2.0, 0, 1000)
    min_separation_m: float = within(1.0, 0, 1000)
    min_portion_m: float = within(0.01, 0, 1000)
    # a perch is placed at least this far from where its sight line starts to be blocked
    # or out of range: a UAV does not land to the centimetre, and a grazing view is fragile
    visibility_margin_m: float = within(0.25, 0, 100)

    @property
    def roof_area_min_m2(self) -> float:
        if self.min_roof_area_m2 is not None:
            return self.min_roof_area_m2
        d = 2 * self.safety_distance_m
        return (self.uav_length_m + d) * (self.uav_width_m + d)
