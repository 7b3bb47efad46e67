"""Exact visible portions of perching edges for a point target (thesis sec. 3.4.1).

Each candidate edge AB and the POI P form a view triangle. For every face whose ground
projection crosses the triangle's, the triangle and the face meet along the line where
their planes intersect; the overlap of the line's stretch inside the triangle and inside
the face is the segment CD of thesis fig. 3.7. Projected from P onto AB, CD blocks an
interval of AB. What is left of AB after all blocked intervals are removed is visible.
"""

from __future__ import annotations

import numpy as np

from planning.perch.convex_clip import clip_line_to_polygon, newell_normals

PARALLEL_EPS = 1e-10
SEGMENT_EPS_M = 1e-7


def blocked_intervals(
    poi: np.ndarray, a: np.ndarray, b: np.ndarray, quads: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For pairs (edge ``a[k]->b[k]``, face ``quads[k]``): blocked ``t`` range on the edge.

    Returns ``(hit, t0, t1)``; ``hit`` is False where the face does not cut the triangle.
    """
    n = len(a)
    if n == 0:
        return np.zeros(0, bool), np.zeros(0), np.zeros(0)
    p = np.broadcast_to(poi, a.shape)
    e1, e2 = a - p, b - p
    n1 = np.cross(e1, e2)
    n2 = newell_normals(quads)
    direction = np.cross(n1, n2)
    dd = np.einsum("ij,ij->i", direction, direction)
    n11 = np.einsum("ij,ij->i", n1, n1)
    n22 = np.einsum("ij,ij->i", n2, n2)
    ok = dd > PARALLEL_EPS * n11 * n22
    # a point on both planes: the one closest to the origin of coordinates
    d1 = np.einsum("ij,ij->i", n1, p)
    d2 = np.einsum("ij,ij->i", n2, quads[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        origin = (np.cross(d1[:, None] * n2 - d2[:, None] * n1, direction)) / dd[:, None]
    origin = np.where(ok[:, None], origin, 0.0)
    tri = np.stack([p, a, b], axis=1)
    lo_t, hi_t = clip_line_to_polygon(origin, direction, tri, n1)
    lo_f, hi_f = clip_line_to_polygon(origin, direction, quads, n2)
    lo, hi = np.maximum(lo_t, lo_f), np.minimum(hi_t, hi_f)
    length = (hi - lo) * np.sqrt(dd)
    hit = ok & np.isfinite(lo) & np.isfinite(hi) & (length > SEGMENT_EPS_M)
    lo, hi = np.where(hit, lo, 0.0), np.where(hit, hi, 0.0)
    t0 = _edge_parameter(origin + lo[:, None] * direction, p, e1, e2)
    t1 = _edge_parameter(origin + hi[:, None] * direction, p, e1, e2)
    t0 = np.where(np.isnan(t0), t1, t0)
    t1 = np.where(np.isnan(t1), t0, t1)
    hit &= ~np.isnan(t0)
    return hit, np.clip(np.minimum(t0, t1), 0, 1), np.clip(np.maximum(t0, t1), 0, 1)


def _edge_parameter(x: np.ndarray, p: np.ndarray, e1: np.ndarray, e2: np.ndarray) -> np.ndarray:
    """Where the ray from P through x (in the triangle's plane) meets AB, as t in [0, 1].

    NaN where x is P itself (every ray through P): that end then blocks no more than the
    other end does.
    """
    w = x - p
    g11 = np.einsum("ij,ij->i", e1, e1)
    g12 = np.einsum("ij,ij->i", e1, e2)
    g22 = np.einsum("ij,ij->i", e2, e2)
    r1 = np.einsum("ij,ij->i", e1, w)
    r2 = np.einsum("ij,ij->i", e2, w)
    det = g11 * g22 - g12 * g12
    with np.errstate(divide="ignore", invalid="ignore"):
        l1 = (r1 * g22 - r2 * g12) / det
        l2 = (r2 * g11 - r1 * g12) / det
        s = l1 + l2
        t = l2 / s
    scale = np.sqrt(np.maximum(g11, g22))
    return np.where(np.abs(s) * scale > SEGMENT_EPS_M, t, np.nan)


def range_interval(poi: np.ndarray, a: np.ndarray, b: np.ndarray, range_m: float):
    """The ``t`` range of each edge within ``range_m`` of the POI (3D), empty where lo > hi."""
    d = b - a
    f = a - poi
    qa = np.einsum("ij,ij->i", d, d)
    qb = 2 * np.einsum("ij,ij->i", f, d)
    qc = np.einsum("ij,ij->i", f, f) - range_m**2
    disc = qb * qb - 4 * qa * qc
    root = np.sqrt(np.maximum(disc, 0))
    with np.errstate(divide="ignore", invalid="ignore"):
        lo = (-qb - root) / (2 * qa)
        hi = (-qb + root) / (2 * qa)
    lo = np.where(disc >= 0, np.maximum(lo, 0.0), 1.0)
    hi = np.where(disc >= 0, np.minimum(hi, 1.0), 0.0)
    return lo, hi


def visible_portions(
    n_edges: int,
    keep_lo: np.ndarray,
    keep_hi: np.ndarray,
    pair_edge: np.ndarray,
    t0: np.ndarray,
    t1: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per edge, ``[keep_lo, keep_hi]`` minus the union of its blocked ``[t0, t1]``.

    Returns flat arrays ``(edge, lo, hi)`` of visible portions. Vectorized: intervals of
    all edges are merged in one pass by offsetting edge ``k``'s parameters by ``2k``.
    """
    # the region outside [keep_lo, keep_hi] is blocked too
    edges = np.arange(n_edges)
    pe = np.concatenate([pair_edge, edges, edges])
    b0 = np.concatenate([t0, np.full(n_edges, -1.0), np.maximum(keep_hi, keep_lo)])
    b1 = np.concatenate([t1, np.minimum(keep_lo, keep_hi), np.full(n_edges, 2.0)])
    offset = 4.0 * pe
    s, e = b0 + offset, b1 + offset
    order = np.lexsort((s, pe))
    s, e, pe = s[order], e[order], pe[order]
    run_end = np.maximum.accumulate(e)
    # a gap opens after interval i when the next interval of the same edge starts later
    gap_lo = run_end[:-1]
    gap_hi = s[1:]
    same_edge = pe[:-1] == pe[1:]
    open_gap = same_edge & (gap_hi > gap_lo)
    edge = pe[:-1][open_gap]
    lo = gap_lo[open_gap] - 4.0 * edge
    hi = gap_hi[open_gap] - 4.0 * edge
    return edge, lo, hi
