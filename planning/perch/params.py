"""Perch-selection parameters; defaults are the thesis's table 3.1."""

from __future__ import annotations

from dataclasses import dataclass

from planning.errors import InputError


@dataclass(frozen=True)
class PerchParams:
    """Thesis table 3.1 (UAV 1 x 1 x 0.5 m, camera 0.5 m up, range 50 m, d_s 1 m, d_e 1 m).

    ``roof_slope_max_deg`` is not in the table; 20 degrees matches the landing-zone limit
    of chapter 4. ``min_roof_area_m2`` of None means the UAV's footprint grown by the
    safety distance on every side.
    """

    uav_length_m: float = 1.0
    uav_width_m: float = 1.0
    uav_height_m: float = 0.5
    camera_height_m: float = 0.5
    camera_range_m: float = 50.0
    safety_distance_m: float = 1.0
    edge_step_m: float = 1.0
    roof_slope_max_deg: float = 20.0
    min_roof_area_m2: float | None = None
    foi_facing_min_deg: float = 95.0
    top_k: int = 3
    corner_preference_m: float = 2.0
    min_separation_m: float = 1.0
    min_portion_m: float = 0.01
    # a perch is placed at least this far from where its sight line starts to be blocked
    # or out of range: a UAV does not land to the centimetre, and a grazing view is fragile
    visibility_margin_m: float = 0.25

    def __post_init__(self) -> None:
        for name in ("uav_length_m", "uav_width_m", "camera_range_m", "edge_step_m"):
            if not getattr(self, name) > 0:
                raise InputError(f"perch parameter {name} must be > 0, got {getattr(self, name)}")
        for name in (
            "uav_height_m",
            "camera_height_m",
            "safety_distance_m",
            "corner_preference_m",
            "min_separation_m",
            "min_portion_m",
            "visibility_margin_m",
        ):
            if getattr(self, name) < 0:
                raise InputError(f"perch parameter {name} must be >= 0, got {getattr(self, name)}")
        if not 0 <= self.roof_slope_max_deg <= 90:
            raise InputError("perch parameter roof_slope_max_deg must be within 0..90 degrees")
        if not 90 <= self.foi_facing_min_deg <= 180:
            raise InputError("perch parameter foi_facing_min_deg must be within 90..180 degrees")
        if self.top_k < 1:
            raise InputError("perch parameter top_k must be >= 1")

    @property
    def roof_area_min_m2(self) -> float:
        if self.min_roof_area_m2 is not None:
            return self.min_roof_area_m2
        d = 2 * self.safety_distance_m
        return (self.uav_length_m + d) * (self.uav_width_m + d)
