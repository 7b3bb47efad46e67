"""What the map shows: buildings by height and the overlays the operator toggles.

``MapScene`` holds the map-frame geometry (ENU metres) of everything drawable; the canvas
turns it into braille for the current view. Building rings are flattened into one vertex
array once, so each frame transforms every vertex in one numpy operation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planning.city.model import City

# colour classes (1..6) by roof height, metres
HEIGHT_BREAKS_M = (10.0, 25.0, 50.0, 100.0, 200.0)
LAYERS = (
    ("buildings", "1", "Buildings"),
    ("hazards", "2", "Hazards"),
    ("surface", "3", "Surface points"),
    ("views", "4", "Vantage points"),
    ("paths", "5", "Paths"),
    ("perches", "6", "Perches"),
    ("vehicles", "7", "Vehicles"),
)


@dataclass
class VehicleMark:
    xy_m: tuple[float, float]
    heading_deg: float
    label: str
    trail_m: list[tuple[float, float]] = field(default_factory=list)


@dataclass
class MapScene:
    city: City
    target_m: tuple[float, float, float] | None = None
    hazards_m: list[tuple[float, float, float]] = field(default_factory=list)
    surface_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    views_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    view_dirs_m: np.ndarray = field(
        default_factory=lambda: np.zeros((0, 2, 3))
    )  # 15 m along each gimbal axis
    paths_m: list[np.ndarray] = field(default_factory=list)
    perch_edges_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3)))
    perches_m: list[tuple[float, float, float]] = field(default_factory=list)
    vehicles: dict[int, VehicleMark] = field(default_factory=dict)

    def __post_init__(self) -> None:
        rings, owner = [], []
        for i, poly in enumerate(self.city.footprints):
            r = np.asarray(poly.exterior.coords)[:, :2]
            rings.append(r)
            owner.append(np.full(len(r), i))
        self.ring_vertices = np.concatenate(rings) if rings else np.zeros((0, 2))
        self.ring_sizes = np.array([len(r) for r in rings], int)
        top = self.city.top_m if len(self.city) else np.zeros(0)
        self.height_class = np.digitize(top, HEIGHT_BREAKS_M) + 1
        self.ring_bounds = (
            np.array([[r[:, 0].min(), r[:, 1].min(), r[:, 0].max(), r[:, 1].max()] for r in rings])
            if rings
            else np.zeros((0, 4))
        )
