"""The thesis's synthetic building shapes as Vantage solids (sec. 2.3.1).

Cuboids, cylinders and regular prisms are extruded footprints, exactly. A dome is a
hemispherical cap; the city model is 2.5D (footprint + height), so a dome becomes a stack
of ``DOME_TIERS`` coaxial cylinders whose radii follow the cap, tagged ``shape="dome"``:
what a camera sees of it and what blocks a sight line then both follow the same solid.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.affinity import rotate

from planning.city.model import Building
from planning.errors import InputError

CIRCLE_SIDES = 32
DOME_TIERS = 6


def _regular(centre, radius_m: float, sides: int, yaw_deg: float) -> shapely.Polygon:
    ang = np.radians(yaw_deg) + np.arange(sides) * 2 * np.pi / sides
    ring = np.column_stack([centre[0] + radius_m * np.cos(ang), centre[1] + radius_m * np.sin(ang)])
    return shapely.orient_polygons(shapely.Polygon(ring))


def shape_buildings(
    ident: str,
    shape: str,
    centre_m,
    size_m,
    height_m: float,
    base_m: float = 0.0,
    yaw_deg: float = 0.0,
    sides=None,
) -> list[Building]:
    """Solids for one ``[[city.building]]`` entry of a scenario file."""
    c = np.asarray(centre_m, float)
    size = np.atleast_1d(np.asarray(size_m, float))
    if height_m <= 0 or (size <= 0).any():
        raise InputError(f"building {ident}: size_m and height_m must be positive")
    top = base_m + height_m
    if shape == "cuboid":
        if len(size) != 2:
            raise InputError(f"building {ident}: a cuboid's size_m is [dx, dy]")
        box = shapely.box(c[0] - size[0] / 2, c[1] - size[1] / 2, c[0] + size[0] / 2, c[1] + size[1] / 2)
        poly = shapely.orient_polygons(rotate(box, yaw_deg, origin=tuple(c)))
        return [Building(ident, poly, base_m, top, shape="cuboid", height_source="shape")]
    if shape in ("cylinder", "dome"):
        if len(size) != 1:
            raise InputError(f"building {ident}: a {shape}'s size_m is [diameter]")
        r = size[0] / 2
        if shape == "cylinder":
            poly = _regular(c, r, CIRCLE_SIDES, yaw_deg)
            return [Building(ident, poly, base_m, top, shape="cylinder", height_source="shape")]
        # tiers at heights h_k with radius r * sqrt(1 - (h_k / H)^2) (a spheroidal cap)
        out = []
        edges = np.linspace(0, height_m, DOME_TIERS + 1)
        for k in range(DOME_TIERS):
            rk = r * np.sqrt(max(1 - (edges[k] / height_m) ** 2, 0.0))
            out.append(
                Building(
                    f"{ident}/{k}",
                    _regular(c, rk, CIRCLE_SIDES, yaw_deg),
                    base_m + edges[k],
                    base_m + edges[k + 1],
                    shape="dome",
                    height_source="shape",
                    is_part=k > 0,
                )
            )
        return out
    if shape == "prism":
        if len(size) != 1 or sides is None or int(sides) < 3:
            raise InputError(f"building {ident}: a prism needs size_m = [circumradius] and sides >= 3")
        poly = _regular(c, size[0], int(sides), yaw_deg)
        return [Building(ident, poly, base_m, top, shape="prism", height_source="shape")]
    raise InputError(f"building {ident}: shape {shape!r} is not cuboid, cylinder, dome or prism")
