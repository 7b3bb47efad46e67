"""City -> one triangle mesh (walls, roofs, undersides), for ray casting and pictures.

Roofs and undersides are triangulated with shapely's constrained Delaunay triangulation,
so courtyards (holes) stay open.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from planning.city.model import City


@dataclass(frozen=True)
class TriangleMesh:
    """``vertices`` (V, 3) metres, ``triangles`` (T, 3) indices, ``building`` (T,) owner index."""

    vertices: np.ndarray
    triangles: np.ndarray
    building: np.ndarray


def city_mesh(city: City) -> TriangleMesh:
    faces = city.faces
    walls = faces.quads[faces.is_wall]
    wall_tris = np.concatenate([walls[:, [0, 1, 2]], walls[:, [0, 2, 3]]])
    wall_owner = np.tile(faces.building[faces.is_wall], 2)
    polys = city.footprints
    tris = shapely.constrained_delaunay_triangles(polys)
    parts, owner = shapely.get_parts(tris, return_index=True)
    xy = shapely.get_coordinates(parts).reshape(-1, 4, 2)[:, :3]
    top = city.top_m[owner][:, None, None] * np.ones((1, 3, 1))
    base = city.base_m[owner][:, None, None] * np.ones((1, 3, 1))
    roofs = np.concatenate([xy, top], axis=2)
    bottoms = np.concatenate([xy, base], axis=2)[:, ::-1]
    all_tris = np.concatenate([wall_tris, roofs, bottoms])
    owners = np.concatenate([wall_owner, owner, owner])
    vertices = all_tris.reshape(-1, 3)
    return TriangleMesh(vertices, np.arange(len(vertices)).reshape(-1, 3), owners)
