"""The city's surface as sampled points with outward normals (sec. 2.3.1): ground, roofs,
façades, at one interval.

Samples sit at cell centres of a grid of the interval (façades: along each wall and up
it). A sample that lies inside another solid (a roof under a taller part, a wall against
a neighbour) is not surface anyone can see and is dropped; what cannot be seen although
it is surface (a narrow courtyard) stays, and coverage reports it as unreachable.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely

from planning.city.model import City
from planning.coverage.surface_cells import SurfaceCells
from planning.errors import InputError

# what the ground grid may allocate (24 B a sample, before the buildings are cut out): the
# whole Singapore CBD extract at 2 m is 1.19 M; whether a plan's skies fit is the planner's
# check (``sky_memory``), since tiles in bands hold far less than one process
MAX_GROUND_SAMPLES = 4_000_000

GROUND, ROOF, FACADE = 0, 1, 2
KIND_NAMES = {GROUND: "ground", ROOF: "roof", FACADE: "facade"}
INSIDE_PROBE_M = 0.05


@dataclass(frozen=True)
class SurfacePoints:
    xyz_m: np.ndarray  # (N, 3)
    normal: np.ndarray  # (N, 3) unit, outward
    kind: np.ndarray  # (N,) GROUND | ROOF | FACADE
    building: np.ndarray  # (N,) index into city.buildings, -1 for ground

    def __len__(self) -> int:
        return len(self.xyz_m)

    @cached_property
    def cells(self) -> SurfaceCells:
        """The points by square column, for the coverage check (built on first use)."""
        return SurfaceCells.of(self.xyz_m)

    def subset(self, mask) -> SurfacePoints:
        return SurfacePoints(self.xyz_m[mask], self.normal[mask], self.kind[mask], self.building[mask])


def _grid_in(poly, interval_m: float) -> np.ndarray:
    x0, y0, x1, y1 = poly.bounds
    xs = (np.floor(x0 / interval_m) + 0.5 + np.arange(int(np.ceil((x1 - x0) / interval_m)) + 2)) * interval_m
    ys = (np.floor(y0 / interval_m) + 0.5 + np.arange(int(np.ceil((y1 - y0) / interval_m)) + 2)) * interval_m
    g = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    return g[shapely.contains_xy(poly, g[:, 0], g[:, 1])]


def _ground_z(city: City, xy: np.ndarray) -> np.ndarray:
    return city.terrain.height_at(xy[:, 0], xy[:, 1]) if city.terrain is not None else np.zeros(len(xy))


def _ground_normals(city: City, xy: np.ndarray) -> np.ndarray:
    if city.terrain is None:
        return np.tile([0.0, 0.0, 1.0], (len(xy), 1))
    h = 0.5 * city.terrain.cell_m
    dzdx = (
        city.terrain.height_at(xy[:, 0] + h, xy[:, 1]) - city.terrain.height_at(xy[:, 0] - h, xy[:, 1])
    ) / (2 * h)
    dzdy = (
        city.terrain.height_at(xy[:, 0], xy[:, 1] + h) - city.terrain.height_at(xy[:, 0], xy[:, 1] - h)
    ) / (2 * h)
    n = np.column_stack([-dzdx, -dzdy, np.ones(len(xy))])
    return n / np.linalg.norm(n, axis=1)[:, None]


def inside_solids(city: City, xyz: np.ndarray) -> np.ndarray:
    """True for points inside some building solid."""
    if not len(city) or not len(xyz):
        return np.zeros(len(xyz), bool)
    pi, bi = city.tree.query(shapely.points(xyz[:, :2]), predicate="intersects")
    z = xyz[pi, 2]
    hit = (z > city.base_m[bi]) & (z < city.top_m[bi])
    out = np.zeros(len(xyz), bool)
    out[pi[hit]] = True
    return out


def sample_surface(city: City, area: shapely.Polygon, interval_m: float) -> SurfacePoints:
    x0, y0, x1, y1 = area.bounds
    cells = (np.ceil((x1 - x0) / interval_m) + 2) * (np.ceil((y1 - y0) / interval_m) + 2)
    if cells > MAX_GROUND_SAMPLES:
        # refused before the grid is allocated (a 22 x 33 km area at 0.1 m asked for 550 GiB)
        raise InputError(
            f"the area ({x1 - x0:,.0f} m x {y1 - y0:,.0f} m) at a {interval_m:g} m interval needs"
            f" {cells:,.0f} ground samples; at most {MAX_GROUND_SAMPLES:,}: coarsen the interval or"
            " cover a smaller area"
        )
    xyz, normal, kind, owner = [], [], [], []

    def add(p, n, k, b):
        xyz.append(p)
        normal.append(n)
        kind.append(np.full(len(p), k))
        owner.append(np.full(len(p), b) if np.isscalar(b) else b)

    g = _grid_in(area, interval_m)
    if len(g):
        add(np.column_stack([g, _ground_z(city, g)]), _ground_normals(city, g), GROUND, -1)
    for i, b in enumerate(city.buildings):
        if not b.footprint.intersects(area):
            continue
        r = _grid_in(b.footprint.intersection(area), interval_m)
        if len(r):
            add(
                np.column_stack([r, np.full(len(r), b.top_m)]), np.tile([0.0, 0.0, 1.0], (len(r), 1)), ROOF, i
            )
        for ring in [b.footprint.exterior, *b.footprint.interiors]:
            c = np.asarray(ring.coords)[:, :2]
            a, e = c[:-1], c[1:]
            d = e - a
            length = np.linalg.norm(d, axis=1)
            levels = b.base_m + (np.arange(max(int(np.floor(b.height_m / interval_m)), 1)) + 0.5) * (
                b.height_m / max(int(np.floor(b.height_m / interval_m)), 1)
            )
            for k in np.flatnonzero(length > 1e-6):
                n_along = max(int(np.floor(length[k] / interval_m)), 1)
                t = (np.arange(n_along) + 0.5) / n_along
                xy = a[k] + t[:, None] * d[k]
                inside = shapely.contains_xy(area, xy[:, 0], xy[:, 1])
                if not inside.any():
                    continue
                xy = xy[inside]
                out = np.array([d[k, 1], -d[k, 0], 0.0]) / length[k]  # right of a CCW ring: outward
                p = np.column_stack([np.repeat(xy, len(levels), axis=0), np.tile(levels, len(xy))])
                add(p, np.tile(out, (len(p), 1)), FACADE, i)
    if not xyz:
        return SurfacePoints(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, int), np.zeros(0, int))
    s = SurfacePoints(
        np.concatenate(xyz), np.concatenate(normal), np.concatenate(kind), np.concatenate(owner)
    )
    probe = s.xyz_m + s.normal * INSIDE_PROBE_M
    hidden = inside_solids(city, probe)
    if city.terrain is not None:
        hidden |= probe[:, 2] < _ground_z(city, probe[:, :2]) - 1e-6
    return s.subset(~hidden)
