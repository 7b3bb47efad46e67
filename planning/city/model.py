"""City model: buildings (2½D extruded footprints), optional terrain, hazards.

A ``Building`` is a solid between ``base_m`` and ``top_m`` over a footprint polygon in
the city's local ENU frame (metres). OSM ``building:part``s are buildings of their own
(with a raised base where ``min_height`` says so); the outline they detail is not kept,
as the Simple 3D Buildings convention asks. The thesis's synthetic shapes (cuboid,
cylinder, dome, prism) are footprints too, with ``shape`` saying which one so that a
dome can be meshed as a dome.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import Polygon

from planning.geo import LocalFrame

if TYPE_CHECKING:
    from planning.city.faces import SolidFaces


@dataclass(frozen=True)
class Building:
    """One solid: ``footprint`` (local metres, exterior counter-clockwise) from ``base_m`` to ``top_m``."""

    id: str
    footprint: Polygon
    base_m: float
    top_m: float
    roof_shape: str = "flat"
    roof_slope_deg: float = 0.0  # NaN: pitched with unknown slope
    height_source: str = "tag"  # tag | levels | default | shape
    is_part: bool = False
    shape: str = "prism"  # prism (extruded footprint) | cuboid | cylinder | dome
    name: str = ""
    tags: Mapping[str, str] = field(default_factory=dict)

    @property
    def height_m(self) -> float:
        return self.top_m - self.base_m

    @property
    def roof_area_m2(self) -> float:
        return float(self.footprint.area)


@dataclass(frozen=True)
class Terrain:
    """A DEM: ``heights_m[row, col]`` at ``origin_m + (col, row) * cell_m`` (row = +y)."""

    heights_m: np.ndarray
    cell_m: float
    origin_m: tuple[float, float] = (0.0, 0.0)

    def height_at(self, x_m, y_m) -> np.ndarray:
        """Bilinear height; points outside the grid take the nearest edge value."""
        h = self.heights_m
        fx = np.clip((np.asarray(x_m, float) - self.origin_m[0]) / self.cell_m, 0, h.shape[1] - 1)
        fy = np.clip((np.asarray(y_m, float) - self.origin_m[1]) / self.cell_m, 0, h.shape[0] - 1)
        x0 = np.clip(np.floor(fx).astype(int), 0, max(h.shape[1] - 2, 0))
        y0 = np.clip(np.floor(fy).astype(int), 0, max(h.shape[0] - 2, 0))
        x1 = np.minimum(x0 + 1, h.shape[1] - 1)
        y1 = np.minimum(y0 + 1, h.shape[0] - 1)
        tx, ty = fx - x0, fy - y0
        top = h[y0, x0] * (1 - tx) + h[y0, x1] * tx
        bottom = h[y1, x0] * (1 - tx) + h[y1, x1] * tx
        return top * (1 - ty) + bottom * ty


@dataclass(frozen=True)
class Hazard:
    """A threat at ``position_m`` (local metres); ``range_m`` bounds its reach where known."""

    position_m: tuple[float, float, float]
    kind: str = "radar"
    range_m: float = math.inf


@dataclass
class LoadReport:
    """What a loader did to the source: counts an operator should see (``vantage map info``)."""

    source: str = ""
    features_read: int = 0
    buildings: int = 0
    parts: int = 0
    outlines_replaced_by_parts: int = 0
    heights_from_tags: int = 0
    heights_from_levels: int = 0
    heights_default: int = 0
    repaired: int = 0
    dropped: dict[str, int] = field(default_factory=dict)
    source_crs: str | None = None  # a projected CRS the source was in (None: WGS84)
    warnings: list[str] = field(default_factory=list)  # for the operator, printed by the CLI

    def drop(self, reason: str) -> None:
        self.dropped[reason] = self.dropped.get(reason, 0) + 1

    def count_height(self, source: str) -> None:
        if source == "levels":
            self.heights_from_levels += 1
        elif source == "default":
            self.heights_default += 1
        else:
            self.heights_from_tags += 1


@dataclass(frozen=True)
class City:
    """Buildings in one local frame, with optional terrain and hazards."""

    buildings: tuple[Building, ...]
    frame: LocalFrame
    terrain: Terrain | None = None
    hazards: tuple[Hazard, ...] = ()
    report: LoadReport = field(default_factory=LoadReport, compare=False)
    name: str = ""

    def __len__(self) -> int:
        return len(self.buildings)

    @cached_property
    def footprints(self) -> np.ndarray:
        """Footprints as a shapely geometry array, index-aligned with ``buildings``."""
        return np.array([b.footprint for b in self.buildings], dtype=object)

    @cached_property
    def base_m(self) -> np.ndarray:
        return np.array([b.base_m for b in self.buildings], dtype=float)

    @cached_property
    def top_m(self) -> np.ndarray:
        return np.array([b.top_m for b in self.buildings], dtype=float)

    def build_indexes(self, faces: bool = False) -> City:
        """Build the spatial indexes now (the footprints', and the walls' with ``faces``), so
        their cost is counted as loading, not as the first query's stage."""
        _ = self.tree
        if faces:
            _ = self.faces.tree
        return self

    @cached_property
    def tree(self) -> shapely.STRtree:
        """Spatial index over the footprints."""
        return shapely.STRtree(self.footprints)

    @cached_property
    def bounds_m(self) -> tuple[float, float, float, float]:
        if not self.buildings:
            return (0.0, 0.0, 0.0, 0.0)
        b = shapely.bounds(self.footprints)
        return (float(b[:, 0].min()), float(b[:, 1].min()), float(b[:, 2].max()), float(b[:, 3].max()))

    @cached_property
    def faces(self) -> SolidFaces:
        """Every wall (and the underside of every raised part) as convex quads."""
        from planning.city.faces import SolidFaces

        return SolidFaces.from_buildings(self.buildings)

    def index_of(self, building_id: str) -> int:
        for i, b in enumerate(self.buildings):
            if b.id == building_id:
                return i
        raise KeyError(building_id)
