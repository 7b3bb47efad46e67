"""The map a simulated vehicle flies in: the surface under it and the buildings it can hit.

The surface is the highest roof whose footprint holds the point, else the terrain (or 0
without one), so a copter descending onto a roof lands on it. A vehicle that reaches the
surface sideways, or too fast, has crashed: that is how a bad plan shows up in the
simulator instead of passing unnoticed.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
import shapely

from planning.city.model import City

TOUCHDOWN_MAX_DESCENT_M_S = 3.0
TOUCHDOWN_MAX_GROUND_SPEED_M_S = 3.0


class SimWorld:
    def __init__(self, city: City | None) -> None:
        self.city = city

    def terrain_m(self, x_m: float, y_m: float) -> float:
        terrain = self.city.terrain if self.city is not None else None
        return float(terrain.height_at(x_m, y_m)) if terrain is not None else 0.0

    def building_under(self, x_m: float, y_m: float) -> int | None:
        """Index of the tallest building whose footprint holds (x, y)."""
        if self.city is None or not len(self.city):
            return None
        hits = self.city.tree.query(shapely.Point(x_m, y_m), predicate="intersects")
        if not len(hits):
            return None
        return int(hits[np.argmax(self.city.top_m[hits])])

    def surface_m(self, x_m: float, y_m: float) -> float:
        i = self.building_under(x_m, y_m)
        ground = self.terrain_m(x_m, y_m)
        return max(ground, float(self.city.top_m[i])) if i is not None else ground

    def building_name(self, index: int) -> str:
        b = self.city.buildings[index]
        return b.name or b.id

    def free_spot_near(self, x_m: float, y_m: float, clearance_m: float = 3.0) -> tuple[float, float]:
        """The nearest point (on a 2 m spiral) with no building within ``clearance_m``."""
        if self.city is None or not len(self.city):
            return x_m, y_m
        for r in np.arange(0.0, 500.0, 2.0):
            n = max(1, int(2 * np.pi * r / 2.0))
            for a in np.linspace(0, 2 * np.pi, n, endpoint=False):
                x, y = x_m + r * np.cos(a), y_m + r * np.sin(a)
                probe = shapely.Point(x, y).buffer(clearance_m)
                if not len(self.city.tree.query(probe, predicate="intersects")):
                    return float(x), float(y)
        return x_m, y_m

    @cached_property
    def mesh(self):
        """The city as triangles, for the LiDAR's ray casts (built on first use)."""
        from planning.city.mesh import city_mesh

        return city_mesh(self.city)
