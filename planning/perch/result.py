"""What the perch planner returns: ranked perches, feasible edges or points, timings."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planning.geo import LocalFrame


@dataclass(frozen=True)
class Perch:
    """One perching spot: where the camera stands (local metres) and on which roof."""

    position_m: tuple[float, float, float]
    distance_m: float
    building_id: str
    building_index: int
    at_corner: bool

    def as_dict(self, frame: LocalFrame) -> dict:
        lat, lon, alt = frame.to_geodetic(np.asarray(self.position_m))
        return {
            "position_local_m": [round(v, 3) for v in self.position_m],
            "lat": float(lat),
            "lon": float(lon),
            "alt_m": round(float(alt), 3),
            "distance_m": round(self.distance_m, 3),
            "building_id": self.building_id,
            "at_corner": self.at_corner,
        }


@dataclass(frozen=True)
class CandidateEdges:
    """Roof edges shrunk by d_s and raised by h_c: segment ``a[i] -> b[i]`` on ``building[i]``."""

    a: np.ndarray  # (E, 3)
    b: np.ndarray  # (E, 3)
    building: np.ndarray  # (E,) int
    corner_a: np.ndarray  # (E,) bool: a is a roof corner
    corner_b: np.ndarray  # (E,) bool

    def __len__(self) -> int:
        return len(self.building)

    def subset(self, keep: np.ndarray) -> CandidateEdges:
        return CandidateEdges(
            self.a[keep], self.b[keep], self.building[keep], self.corner_a[keep], self.corner_b[keep]
        )

    @property
    def length_m(self) -> np.ndarray:
        return np.linalg.norm(self.b - self.a, axis=1)


@dataclass(frozen=True)
class PerchPlan:
    """The planner's answer for one target."""

    target_kind: str
    perches: tuple[Perch, ...]
    candidate_edges: CandidateEdges
    feasible_edges_m: np.ndarray  # (S, 2, 3) visible portions (POI); empty for an FOI
    feasible_edge_index: np.ndarray  # (S,) which candidate edge each portion lies on
    feasible_points_m: np.ndarray  # (Q, 3) feasible perching points (FOI); empty for a POI
    candidate_points_m: np.ndarray  # (Q', 3) discretized candidate points (FOI)
    timing_s: dict[str, float]
    counts: dict[str, int] = field(default_factory=dict)

    def as_dict(self, frame: LocalFrame) -> dict:
        """The plan as plain JSON-ready data (local metres, WGS84 degrees for perches)."""
        return {
            "target_kind": self.target_kind,
            "frame": frame.as_dict(),
            "perches": [p.as_dict(frame) for p in self.perches],
            "feasible_edges": np.round(self.feasible_edges_m, 3).tolist(),
            "feasible_points": np.round(self.feasible_points_m, 3).tolist(),
            "counts": dict(self.counts),
            "timing_s": {k: round(v, 6) for k, v in self.timing_s.items()},
        }
