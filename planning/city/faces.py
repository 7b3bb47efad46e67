"""The boundary of every building solid as convex planar quads, for exact sight-line tests.

Walls are vertical rectangles over each footprint edge (holes included). The underside of
a raised part (``base_m > 0``) is triangulated (constrained Delaunay) so that a sight line
passing under a canopy or a sky bridge from below is caught: with both ends of a sight
line outside every solid, a line that meets a solid crosses a wall or an underside (it
cannot enter through a roof and leave through a roof). Triangles are stored as quads with
the first vertex repeated, so one kernel serves both.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely

from planning.city.model import Building

RAISED_BASE_M = 0.05


@dataclass(frozen=True)
class SolidFaces:
    """``quads[k]`` (4 x 3 vertices, counter-clockwise about its outward normal) of ``building[k]``."""

    quads: np.ndarray  # (F, 4, 3)
    building: np.ndarray  # (F,) int
    is_wall: np.ndarray  # (F,) bool

    @classmethod
    def from_buildings(cls, buildings: Sequence[Building]) -> SolidFaces:
        if not buildings:
            return cls(np.zeros((0, 4, 3)), np.zeros(0, int), np.zeros(0, bool))
        polys = np.array([b.footprint for b in buildings], dtype=object)
        base = np.array([b.base_m for b in buildings])
        top = np.array([b.top_m for b in buildings])
        rings, ring_owner = shapely.get_rings(polys, return_index=True)
        coords, coord_ring = shapely.get_coordinates(rings, return_index=True)
        same = coord_ring[:-1] == coord_ring[1:]
        s, e = coords[:-1][same], coords[1:][same]
        owner = ring_owner[coord_ring[:-1][same]]
        keep = np.hypot(*(e - s).T) > 1e-9
        s, e, owner = s[keep], e[keep], owner[keep]
        zb, zt = base[owner], top[owner]
        walls = np.stack(
            [
                np.column_stack([s, zb]),
                np.column_stack([e, zb]),
                np.column_stack([e, zt]),
                np.column_stack([s, zt]),
            ],
            axis=1,
        )
        quads, owners = [walls], [owner]
        raised = np.flatnonzero(base > RAISED_BASE_M)
        if raised.size:
            tris = shapely.constrained_delaunay_triangles(polys[raised])
            parts, part_owner = shapely.get_parts(tris, return_index=True)
            if parts.size:
                xy = shapely.get_coordinates(parts).reshape(-1, 4, 2)[:, :3]
                z = base[raised[part_owner]][:, None, None] * np.ones((1, 3, 1))
                tri = np.concatenate([xy, z], axis=2)
                # the underside faces down: order the triangle clockwise seen from above
                e1, e2 = tri[:, 1, :2] - tri[:, 0, :2], tri[:, 2, :2] - tri[:, 0, :2]
                area = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
                tri[area > 0] = tri[area > 0][:, ::-1]
                quads.append(np.concatenate([tri, tri[:, :1]], axis=1))
                owners.append(raised[part_owner])
        quads_all = np.concatenate(quads)
        return cls(quads_all, np.concatenate(owners), np.arange(len(quads_all)) < len(walls))

    def __len__(self) -> int:
        return len(self.building)

    @cached_property
    def footprints_2d(self) -> np.ndarray:
        """Each face projected to the ground (a segment for a wall, a triangle otherwise)."""
        walls = shapely.linestrings(self.quads[self.is_wall][:, :2, :2])
        caps = shapely.polygons(self.quads[~self.is_wall][:, :, :2])
        return np.concatenate([walls, caps])

    @cached_property
    def tree(self) -> shapely.STRtree:
        return shapely.STRtree(self.footprints_2d)

    @cached_property
    def z_min(self) -> np.ndarray:
        return self.quads[:, :, 2].min(axis=1)

    @cached_property
    def z_max(self) -> np.ndarray:
        return self.quads[:, :, 2].max(axis=1)
