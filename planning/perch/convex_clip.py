"""Clipping a line to a convex planar polygon, vectorized (Cyrus–Beck).

This is the "intersection of a polygon and a line in its plane" step of thesis fig. 3.7
(Schneider and Eberly 2002), over arrays of pairs at once. Written here because no
library offers it batched over many (line, polygon) pairs; shapely works in 2D only.
"""

from __future__ import annotations

import numpy as np

EPS = 1e-9


def newell_normals(polys: np.ndarray) -> np.ndarray:
    """Area-weighted normals of planar polygons ``(N, V, 3)``; counter-clockwise about them."""
    nxt = np.roll(polys, -1, axis=1)
    return np.stack(
        [
            np.sum((polys[..., 1] - nxt[..., 1]) * (polys[..., 2] + nxt[..., 2]), axis=1),
            np.sum((polys[..., 2] - nxt[..., 2]) * (polys[..., 0] + nxt[..., 0]), axis=1),
            np.sum((polys[..., 0] - nxt[..., 0]) * (polys[..., 1] + nxt[..., 1]), axis=1),
        ],
        axis=1,
    )


def clip_line_to_polygon(
    origin: np.ndarray, direction: np.ndarray, polys: np.ndarray, normals: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Parameter range [lo, hi] of ``origin + u * direction`` inside each convex polygon.

    The line must lie in the polygon's plane. Empty where ``lo > hi``. Repeated vertices
    (a triangle stored as a quad) give zero-length edges, whose constraint is void.
    """
    lo = np.full(len(origin), -np.inf)
    hi = np.full(len(origin), np.inf)
    nv = polys.shape[1]
    for i in range(nv):
        v0 = polys[:, i]
        edge = polys[:, (i + 1) % nv] - v0
        inward = np.cross(normals, edge)
        a = np.einsum("ij,ij->i", inward, origin - v0)
        b = np.einsum("ij,ij->i", inward, direction)
        scale = np.linalg.norm(inward, axis=1) * np.linalg.norm(direction, axis=1)
        parallel = np.abs(b) <= EPS * np.maximum(scale, EPS)
        with np.errstate(divide="ignore", invalid="ignore"):
            u = -a / b
        lo = np.where(~parallel & (b > 0), np.maximum(lo, u), lo)
        hi = np.where(~parallel & (b < 0), np.minimum(hi, u), hi)
        outside = parallel & (a < -EPS * np.maximum(np.linalg.norm(inward, axis=1), EPS))
        hi = np.where(outside, -np.inf, hi)
    return lo, hi
