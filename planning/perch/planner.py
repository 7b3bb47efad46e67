"""Perch planner pipeline (thesis ch. 3): preliminary selection, precise selection, ranking.

``plan_perch(city, target, params)`` returns a ``PerchPlan`` with the top perches, the
feasible edge portions (POI) or points (FOI), and the time of each stage.
"""

from __future__ import annotations

import numpy as np
import shapely

from planning.city.faces import RAISED_BASE_M
from planning.city.model import City
from planning.errors import InputError, NoSolutionError
from planning.perch.candidates import candidate_edges, preliminary_buildings, segment_point_distance
from planning.perch.params import PerchParams
from planning.perch.ranking import rank_perches
from planning.perch.result import CandidateEdges, PerchPlan
from planning.perch.target import Foi, Poi, Target
from planning.perch.view_pyramid import pyramids_meet_faces
from planning.perch.view_triangle import blocked_intervals, range_interval, visible_portions
from planning.timing import StageTimer

INSIDE_TOLERANCE_M = 1e-6


FRONT_PROBE_M = 0.05


def check_target(city: City, target: Target, range_m: float) -> None:
    """A target must lie on the map (its buildings' extent grown by the camera range) and
    outside every solid (on a surface is fine); an FOI must face out of its building."""
    xmin, ymin, xmax, ymax = city.bounds_m
    xmin, ymin, xmax, ymax = xmin - range_m, ymin - range_m, xmax + range_m, ymax + range_m
    points = list(target.points_m)
    if isinstance(target, Foi):
        front = target.centre_m + FRONT_PROBE_M * target.normal
        for i in city.tree.query(shapely.Point(front[0], front[1]), predicate="intersects"):
            b = city.buildings[i]
            if b.footprint.contains(shapely.Point(front[0], front[1])) and b.base_m < front[2] < b.top_m:
                raise InputError(
                    f"the face of interest faces into building {b.id}; list its corners "
                    "counter-clockwise as seen from the side the camera should watch"
                )
    for p in points:
        tol = INSIDE_TOLERANCE_M
        if not (xmin - tol <= p[0] <= xmax + tol and ymin - tol <= p[1] <= ymax + tol):
            raise InputError(
                f"target ({p[0]:.1f}, {p[1]:.1f}) m is outside the map "
                f"(x {xmin:.0f}..{xmax:.0f}, y {ymin:.0f}..{ymax:.0f} m)"
            )
        pt = shapely.Point(p[0], p[1])
        for i in city.tree.query(pt, predicate="intersects"):
            b = city.buildings[i]
            inside_2d = b.footprint.buffer(-INSIDE_TOLERANCE_M).contains(pt)
            # on a roof or under a raised part's underside is outside; on the ground under a
            # ground-standing building is inside it
            floor = (
                b.base_m - INSIDE_TOLERANCE_M if b.base_m <= RAISED_BASE_M else b.base_m + INSIDE_TOLERANCE_M
            )
            if inside_2d and floor < p[2] < b.top_m - INSIDE_TOLERANCE_M:
                raise InputError(
                    f"target point ({p[0]:.2f}, {p[1]:.2f}, {p[2]:.2f}) m is inside building {b.id}"
                )


def _faces_near(city: City, hulls: np.ndarray, z_lo: np.ndarray, z_hi: np.ndarray):
    """(query, face) pairs whose ground projections meet and whose heights overlap."""
    q, f = city.faces.tree.query(hulls, predicate="intersects")
    ok = (city.faces.z_max[f] > z_lo[q]) & (city.faces.z_min[f] < z_hi[q])
    return q[ok], f[ok]


def _precise_poi(city, edges: CandidateEdges, poi: np.ndarray, params: PerchParams, timer: StageTimer):
    with timer.stage("view_triangles"):
        tri = np.stack([np.broadcast_to(poi[:2], (len(edges), 2)), edges.a[:, :2], edges.b[:, :2]], axis=1)
        hulls = shapely.convex_hull(shapely.multipoints(tri))
        z = np.concatenate([edges.a[:, 2:], np.full((len(edges), 1), poi[2])], axis=1)
        pair_edge, pair_face = _faces_near(city, hulls, z.min(axis=1), z.max(axis=1))
    with timer.stage("face_intersections"):
        hit, t0, t1 = blocked_intervals(
            poi, edges.a[pair_edge], edges.b[pair_edge], city.faces.quads[pair_face]
        )
    with timer.stage("visible_portions"):
        lo_r, hi_r = range_interval(poi, edges.a, edges.b, params.camera_range_m)
        edge, lo, hi = visible_portions(len(edges), lo_r, hi_r, pair_edge[hit], t0[hit], t1[hit])
        long_enough = (hi - lo) * edges.length_m[edge] >= params.min_portion_m
        edge, lo, hi = edge[long_enough], lo[long_enough], hi[long_enough]
    return edge, lo, hi, len(pair_edge)


def _poi_spots(edges: CandidateEdges, edge, lo, hi, poi, margin_m: float):
    """Per visible portion: the point nearest the POI, and its corner ends.

    Ends of a portion where the view becomes blocked (not the edge's own ends) are kept
    ``margin_m`` away from; portions too short for that give no spot.
    """
    margin_t = margin_m / edges.length_m[edge]
    lo_s = np.where(lo > 0.0, lo + margin_t, lo)
    hi_s = np.where(hi < 1.0, hi - margin_t, hi)
    room = lo_s <= hi_s
    edge, lo, hi, lo_s, hi_s = edge[room], lo[room], hi[room], lo_s[room], hi_s[room]
    a, d = edges.a[edge], edges.b[edge] - edges.a[edge]
    t_near = np.clip(np.einsum("ij,ij->i", poi - a, d) / np.einsum("ij,ij->i", d, d), lo_s, hi_s)
    start_corner = (lo <= 0.0) & edges.corner_a[edge]
    end_corner = (hi >= 1.0) & edges.corner_b[edge]
    t = np.concatenate([t_near, np.zeros(start_corner.sum()), np.ones(end_corner.sum())])
    which = np.concatenate([edge, edge[start_corner], edge[end_corner]])
    corner = np.concatenate(
        [
            (t_near <= 0.0) & edges.corner_a[edge] | (t_near >= 1.0) & edges.corner_b[edge],
            np.ones(start_corner.sum() + end_corner.sum(), bool),
        ]
    )
    pos = edges.a[which] + t[:, None] * (edges.b[which] - edges.a[which])
    return pos, edges.building[which], corner


def _candidate_points(edges: CandidateEdges, step_m: float):
    n = np.maximum(2, np.ceil(edges.length_m / step_m).astype(int) + 1)
    edge = np.repeat(np.arange(len(edges)), n)
    first = np.repeat(np.cumsum(n) - n, n)
    t = (np.arange(n.sum()) - first) / np.repeat(n - 1, n)
    pos = edges.a[edge] + t[:, None] * (edges.b[edge] - edges.a[edge])
    corner = (t == 0) & edges.corner_a[edge] | (t == 1) & edges.corner_b[edge]
    return pos, edge, corner


def _precise_foi(city, edges: CandidateEdges, foi: Foi, params: PerchParams, timer: StageTimer):
    corners = foi.points_m
    with timer.stage("candidate_points"):
        pos, edge, corner = _candidate_points(edges, params.edge_step_m)
    with timer.stage("range_and_facing"):
        to_corner = corners[None, :, :] - pos[:, None, :]
        dist = np.linalg.norm(to_corner, axis=2)
        cos = np.einsum("nkj,j->nk", to_corner, foi.normal) / np.maximum(dist, 1e-12)
        ok = np.all(dist <= params.camera_range_m, axis=1)
        ok &= np.all(cos <= np.cos(np.radians(params.foi_facing_min_deg)), axis=1)
    with timer.stage("view_pyramids"):
        live_edges = np.unique(edge[ok])
        pts = np.concatenate(
            [
                np.stack([edges.a[live_edges], edges.b[live_edges]], axis=1),
                np.broadcast_to(corners, (len(live_edges), 4, 3)),
            ],
            axis=1,
        )
        hulls = shapely.convex_hull(shapely.multipoints(pts[:, :, :2]))
        q, face = _faces_near(city, hulls, pts[:, :, 2].min(axis=1), pts[:, :, 2].max(axis=1))
        # expand (edge, face) pairs to (point, face) pairs for the points that passed
        pass_idx = np.flatnonzero(ok)
        order = np.argsort(edge[pass_idx], kind="stable")
        pass_idx = pass_idx[order]
        pe = edge[pass_idx]
        start = np.searchsorted(pe, live_edges[q], side="left")
        stop = np.searchsorted(pe, live_edges[q], side="right")
        count = stop - start
        pair_face = np.repeat(face, count)
        offsets = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        pair_point = pass_idx[np.repeat(start, count) + offsets]
    with timer.stage("pyramid_face_checks"):
        hit = pyramids_meet_faces(pos[pair_point], corners, city.faces.quads[pair_face])
        blocked = np.zeros(len(pos), bool)
        blocked[pair_point[hit]] = True
        feasible = ok & ~blocked
    return pos, edge, corner, feasible, len(pair_point)


def plan_perch(city: City, target: Target, params: PerchParams = PerchParams()) -> PerchPlan:
    """Top perches for ``target`` on ``city`` (thesis ch. 3); raises NoSolutionError if none."""
    timer = StageTimer()
    check_target(city, target, params.camera_range_m)
    points = target.points_m
    counts: dict[str, int] = {}
    with timer.stage("preliminary"):
        bld, c = preliminary_buildings(city, points, params)
        counts.update(c)
        edges = candidate_edges(city, bld, params)
        near = np.ones(len(edges), bool)
        for p in points:
            near &= segment_point_distance(edges.a, edges.b, p) <= params.camera_range_m
        if isinstance(target, Foi):
            # an edge entirely behind the FOI's plane can never face it
            side = np.maximum(
                (edges.a - target.centre_m) @ target.normal, (edges.b - target.centre_m) @ target.normal
            )
            near &= side > 0
        edges = edges.subset(near)
        counts["candidate_edges"] = len(edges)
    empty2 = np.zeros((0, 2, 3))
    if isinstance(target, Poi):
        poi = target.centre_m
        edge, lo, hi, pairs = _precise_poi(city, edges, poi, params, timer)
        counts["edge_face_pairs"] = pairs
        with timer.stage("ranking"):
            pos, spot_bld, corner = _poi_spots(edges, edge, lo, hi, poi, params.visibility_margin_m)
            perches = rank_perches(city, pos, spot_bld, corner, poi, params)
        a, d = edges.a[edge], edges.b[edge] - edges.a[edge]
        feasible_edges = np.stack([a + lo[:, None] * d, a + hi[:, None] * d], axis=1) if len(edge) else empty2
        feasible_points = candidate_points = np.zeros((0, 3))
        counts["feasible_edges"] = len(edge)
    else:
        pos, edge, corner, feasible, pairs = _precise_foi(city, edges, target, params, timer)
        counts["candidate_points"] = len(pos)
        counts["point_face_pairs"] = pairs
        counts["feasible_points"] = int(feasible.sum())
        with timer.stage("ranking"):
            perches = rank_perches(
                city, pos[feasible], edges.building[edge[feasible]], corner[feasible], target.centre_m, params
            )
        feasible_edges, feasible_points, candidate_points = empty2, pos[feasible], pos
        edge = np.zeros(0, int)
    if not perches:
        raise NoSolutionError(
            f"no feasible perch for the {target.kind.upper()} within {params.camera_range_m:g} m "
            f"({counts.get('buildings_in_range', 0)} roofs in range, "
            f"{counts.get('candidate_edges', 0)} candidate edges)"
        )
    return PerchPlan(
        target_kind=target.kind,
        perches=perches,
        candidate_edges=edges,
        feasible_edges_m=feasible_edges,
        feasible_edge_index=edge,
        feasible_points_m=feasible_points,
        candidate_points_m=candidate_points,
        timing_s=timer.as_dict(),
        counts=counts,
    )
