"""Candidate perching edges and the preliminary selection (thesis sec. 3.1–3.3).

Roofs are shrunk inward by the safety distance d_s (mitred, so corners stay corners) and
raised by the camera height h_c. Pieces of edges where the UAV would stand inside
another solid (a taller part standing on the same roof) are cut away.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from planning.city.model import City
from planning.perch.params import PerchParams
from planning.perch.result import CandidateEdges

CORNER_TURN_DEG = 20.0


def preliminary_buildings(city: City, points_m: np.ndarray, params: PerchParams) -> tuple[np.ndarray, dict]:
    """Indices of buildings in range of every target point, large and flat enough."""
    counts: dict[str, int] = {}
    in_range = None
    for p in points_m:
        # a roof edge at height z can only be within range if its 2D distance is
        hits = city.tree.query(shapely.Point(p[0], p[1]), predicate="dwithin", distance=params.camera_range_m)
        in_range = set(hits.tolist()) if in_range is None else in_range & set(hits.tolist())
    idx = np.array(sorted(in_range or ()), dtype=int)
    counts["buildings_in_range"] = len(idx)
    if not len(idx):
        return idx, counts
    area = shapely.area(city.footprints[idx])
    slope = np.array([city.buildings[i].roof_slope_deg for i in idx])
    big = area >= params.roof_area_min_m2
    flat = np.nan_to_num(slope, nan=90.0) <= params.roof_slope_max_deg
    counts["rejected_small_roof"] = int((~big).sum())
    counts["rejected_steep_roof"] = int((big & ~flat).sum())
    return idx[big & flat], counts


def candidate_edges(city: City, buildings: np.ndarray, params: PerchParams) -> CandidateEdges:
    """Shrunk, raised roof edges of ``buildings``, with corner flags, clear of other solids."""
    empty = CandidateEdges(
        np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, int), np.zeros(0, bool), np.zeros(0, bool)
    )
    if not len(buildings):
        return empty
    shrunk = shapely.buffer(city.footprints[buildings], -params.safety_distance_m, join_style="mitre")
    shrunk = shapely.orient_polygons(shrunk)
    parts, part_owner = shapely.get_parts(shrunk, return_index=True)
    keep = ~shapely.is_empty(parts) & (shapely.area(parts) > 0)
    parts, part_owner = parts[keep], part_owner[keep]
    if not len(parts):
        return empty
    rings, ring_part = shapely.get_rings(parts, return_index=True)
    coords, coord_ring = shapely.get_coordinates(rings, return_index=True)
    same = coord_ring[:-1] == coord_ring[1:]
    a2, b2 = coords[:-1][same], coords[1:][same]
    owner = buildings[part_owner[ring_part[coord_ring[:-1][same]]]]
    ring_of_edge = coord_ring[:-1][same]
    nonzero = np.hypot(*(b2 - a2).T) > 1e-6
    a2, b2, owner, ring_of_edge = a2[nonzero], b2[nonzero], owner[nonzero], ring_of_edge[nonzero]
    corner_a, corner_b = _corner_flags(a2, b2, ring_of_edge)
    z = city.top_m[owner] + params.camera_height_m
    edges = CandidateEdges(np.column_stack([a2, z]), np.column_stack([b2, z]), owner, corner_a, corner_b)
    return _cut_inside_other_solids(city, edges, params)


def _corner_flags(a: np.ndarray, b: np.ndarray, ring: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A vertex is a corner where the ring turns by more than ``CORNER_TURN_DEG``."""
    d = b - a
    heading = np.arctan2(d[:, 1], d[:, 0])
    # previous edge within the same ring (rings are closed: the first follows the last)
    idx = np.arange(len(a))
    first = np.r_[True, ring[1:] != ring[:-1]]
    last = np.r_[ring[1:] != ring[:-1], True]
    ring_first = np.maximum.accumulate(np.where(first, idx, 0))
    prev = np.where(first, 0, idx - 1)
    # the first edge's predecessor is the ring's last edge
    last_of_ring = np.zeros(len(a), int)
    last_of_ring[ring_first[last]] = idx[last]
    prev = np.where(first, last_of_ring[idx], prev)
    turn = np.abs(np.angle(np.exp(1j * (heading - heading[prev]))))
    corner_a = turn > math.radians(CORNER_TURN_DEG)
    nxt = np.empty(len(a), int)
    nxt[prev] = idx
    return corner_a, corner_a[nxt]


def _cut_inside_other_solids(city: City, edges: CandidateEdges, params: PerchParams) -> CandidateEdges:
    """Remove edge pieces where the UAV's body (roof to roof + UAV height) is inside another solid."""
    lines = shapely.linestrings(np.stack([edges.a[:, :2], edges.b[:, :2]], axis=1))
    pair_edge, pair_bld = city.tree.query(lines, predicate="intersects")
    roof = city.top_m[edges.building[pair_edge]]
    other = pair_bld != edges.building[pair_edge]
    clash = (
        other & (city.base_m[pair_bld] < roof + params.uav_height_m) & (city.top_m[pair_bld] > roof + 1e-6)
    )
    pair_edge, pair_bld = pair_edge[clash], pair_bld[clash]
    if not len(pair_edge):
        return edges
    bad = np.unique(pair_edge)
    good = np.setdiff1d(np.arange(len(edges)), bad)
    pieces_a, pieces_b, pieces_bld, ca, cb = [], [], [], [], []
    for e in bad:
        blockers = shapely.union_all(city.footprints[pair_bld[pair_edge == e]])
        rest = shapely.difference(lines[e], blockers)
        for piece in shapely.get_parts(rest):
            xy = shapely.get_coordinates(piece)
            if len(xy) < 2 or math.dist(xy[0], xy[-1]) < params.min_portion_m:
                continue
            z = edges.a[e, 2]
            pieces_a.append([*xy[0], z])
            pieces_b.append([*xy[-1], z])
            pieces_bld.append(edges.building[e])
            ca.append(bool(edges.corner_a[e]) and math.dist(xy[0], edges.a[e, :2]) < 1e-6)
            cb.append(bool(edges.corner_b[e]) and math.dist(xy[-1], edges.b[e, :2]) < 1e-6)
    kept = edges.subset(good)
    if not pieces_a:
        return kept
    return CandidateEdges(
        np.concatenate([kept.a, np.array(pieces_a)]),
        np.concatenate([kept.b, np.array(pieces_b)]),
        np.concatenate([kept.building, np.array(pieces_bld, int)]),
        np.concatenate([kept.corner_a, np.array(ca, bool)]),
        np.concatenate([kept.corner_b, np.array(cb, bool)]),
    )


def segment_point_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
    """3D distance from ``p`` to each segment ``a[i] -> b[i]``."""
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-12), 0, 1)
    return np.linalg.norm(a + t[:, None] * d - p, axis=1)
