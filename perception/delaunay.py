"""Delaunay triangles of 2D points as vertex indices, by OpenCV's ``Subdiv2D``.

The alpha shape of every roof cluster starts from its Delaunay triangulation, 20 ms of a
real Delft patch's 6,400 thinned points with scipy's Qhull. OpenCV's incremental
triangulation took 13 ms for the same points (``benchmarks/landing_speed_ab.py`` measures
the check with it), and its triangles with a circumradius under the roofs' alpha were the
same, all 83,103 of nine patches. It gives triangles as vertex coordinates, with four
virtual vertices far outside; this finds each corner's index by its exact float32 bits and
drops the triangles on a virtual vertex (those are never under alpha). Written here
because OpenCV offers the triangulation but not the indices.
"""

from __future__ import annotations

import cv2
import numpy as np

from planning.columns import column_max, column_min


def _bits(xy32: np.ndarray) -> np.ndarray:
    """One 64-bit key per point of a (..., 2) float32 array: its two coordinates' bits."""
    u = xy32.view(np.uint32).astype(np.uint64)
    return (u[..., 0] << np.uint64(32)) | u[..., 1]


def delaunay_triangles(xy: np.ndarray) -> np.ndarray:
    """(T, 3) vertex indices of the Delaunay triangles of (N, 2) points (none for fewer
    than 3, or all on a line). Points are moved next to the origin first, so float32 keeps
    them to a few micrometres."""
    if len(xy) < 3:
        return np.zeros((0, 3), np.intp)
    q = np.ascontiguousarray(xy - column_min(xy), np.float32)
    span = np.ceil(column_max(q)).astype(int)
    subdiv = cv2.Subdiv2D((-1, -1, int(span[0]) + 3, int(span[1]) + 3))
    subdiv.insert(q)
    corners = np.ascontiguousarray(subdiv.getTriangleList(), np.float32).reshape(-1, 3, 2)
    keys = _bits(q)
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    wanted = _bits(corners)
    at = np.minimum(np.searchsorted(sorted_keys, wanted), len(q) - 1)
    real = (sorted_keys[at] == wanted).all(axis=1)
    return order[at[real]]
