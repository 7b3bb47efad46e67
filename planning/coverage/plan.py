"""A coverage plan as it is reported and flown: per UAV its loop and the photos on it, and
the verified coverage of the whole."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planning.coverage.path import Loop
from planning.coverage.surface import SurfacePoints


@dataclass(frozen=True)
class VantagePoint:
    position_m: np.ndarray  # where the photo is taken (on the loop)
    view_dir: np.ndarray  # unit gimbal axis, ENU
    target: int  # the surface point the view was built for
    covers: np.ndarray  # surface point ids imaged (verified)


@dataclass(frozen=True)
class UavPlan:
    vantage_points: list[VantagePoint]
    loop: Loop

    @property
    def length_m(self) -> float:
        return self.loop.length_m


@dataclass(frozen=True)
class CoveragePlan:
    surface: SurfacePoints
    uavs: list[UavPlan]
    reachable: np.ndarray  # (N,) bool
    covered: np.ndarray  # (N,) bool, verified
    exposure: dict[str, float]
    timing_s: dict[str, float]
    notes: dict[str, str] = field(default_factory=dict)
    candidates: int = 0
    tiles: tuple = ()  # a tiled plan's per-tile report (``TileReport``); empty in one process
    airspeed_m_s: float = 15.0  # the cruise airspeed the loops' periods are flown at
    revisit_goal_s: float | None = None  # the period the fleet was sized for (None: --uavs)

    @property
    def periods_s(self) -> list[float]:
        """Each UAV's loop flown once at the cruise airspeed."""
        return [u.length_m / self.airspeed_m_s for u in self.uavs]

    @property
    def revisit_s(self) -> float:
        """The revisit the fleet achieves: its longest loop's period."""
        return max(self.periods_s, default=0.0)

    @property
    def coverage_fraction(self) -> float:
        """Verified share of the reachable surface points."""
        return float(self.covered[self.reachable].mean()) if self.reachable.any() else 1.0

    @property
    def unreachable_points(self) -> int:
        return int((~self.reachable).sum())

    @property
    def feasible(self) -> bool:
        return all(u.loop.check.ok for u in self.uavs)

    def as_dict(self) -> dict:
        return {
            "surface_points_m": np.round(self.surface.xyz_m, 3).tolist(),
            "uavs": [
                {
                    "vantage_points": [
                        {
                            "position_m": np.round(v.position_m, 3).tolist(),
                            "view_dir": np.round(v.view_dir, 4).tolist(),
                            "covers": v.covers.tolist(),
                        }
                        for v in u.vantage_points
                    ],
                    "path_m": np.round(u.loop.samples_m, 3).tolist(),
                    "length_m": round(u.length_m, 2),
                    "period_s": round(u.length_m / self.airspeed_m_s, 1),
                    "limits": {
                        "ok": u.loop.check.ok,
                        "violations": list(u.loop.check.violations),
                        "turn_radius_min_m": round(1 / max(u.loop.check.curvature_max, 1e-9), 2),
                        "climb_max_deg": round(u.loop.check.climb_max_deg, 2),
                        "clearance_min_m": round(u.loop.check.clearance_min_m, 2),
                    },
                }
                for u in self.uavs
            ],
            "uav_count": len(self.uavs),
            "revisit_s": round(self.revisit_s, 1),
            "revisit_goal_s": self.revisit_goal_s,
            "airspeed_m_s": self.airspeed_m_s,
            "coverage_fraction": round(self.coverage_fraction, 5),
            "covered_points": int(self.covered.sum()),
            "reachable_points": int(self.reachable.sum()),
            "unreachable_points": self.unreachable_points,
            "exposure": {k: round(v, 6) for k, v in self.exposure.items()},
            "feasible": self.feasible,
            "notes": self.notes,
            "timing_s": {k: round(v, 4) for k, v in self.timing_s.items()},
            **({"tiles": [t.as_dict() for t in self.tiles]} if self.tiles else {}),
        }
