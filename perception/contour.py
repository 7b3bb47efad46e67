"""Roof boundaries from filtered roof points (thesis sec. 4.4): alpha shape and raster.

The alpha shape keeps the Delaunay triangles of the XY-projected points whose
circumradius is under alpha_h; its boundary is every edge that only one kept triangle
has. Written here (on scipy's Delaunay) because no maintained library offers a
vectorized 2D alpha-shape boundary; Open3D's alpha shapes are 3D surface meshes.
Points are first thinned to one per raster cell: the boundary is drawn at that
resolution anyway, and it keeps the triangulation cheap at a million points.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy.spatial import Delaunay, QhullError

from perception.params import ContourParams
from planning.city.raster import RasterFrame


def thin_to_grid(xy: np.ndarray, cell_m: float) -> np.ndarray:
    """One point (the first) per ``cell_m`` square."""
    keys = np.floor(xy / cell_m).astype(np.int64)
    _, first = np.unique(keys, axis=0, return_index=True)
    return xy[np.sort(first)]


def alpha_boundary(xy: np.ndarray, alpha_m: float) -> np.ndarray:
    """Boundary edges (E, 2, 2) of the alpha shape of 2D points."""
    if len(xy) < 3:
        return np.zeros((0, 2, 2))
    try:
        tri = Delaunay(xy)
    except QhullError:
        return np.zeros((0, 2, 2))
    s = tri.simplices
    a, b, c = xy[s[:, 0]], xy[s[:, 1]], xy[s[:, 2]]
    la, lb, lc = np.linalg.norm(b - c, axis=1), np.linalg.norm(a - c, axis=1), np.linalg.norm(a - b, axis=1)
    cross = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        circumradius = la * lb * lc / (2 * cross)
    kept = s[circumradius < alpha_m]
    if not len(kept):
        return np.zeros((0, 2, 2))
    edges = np.sort(np.concatenate([kept[:, [0, 1]], kept[:, [1, 2]], kept[:, [2, 0]]]), axis=1)
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    boundary = uniq[counts == 1]
    return np.stack([xy[boundary[:, 0]], xy[boundary[:, 1]]], axis=1)


def roof_boundaries(
    xyz: np.ndarray,
    cluster: np.ndarray,
    p: ContourParams = ContourParams(),
    sensor_xyz: np.ndarray | None = None,
    range_max_m: float | None = None,
) -> np.ndarray:
    """Alpha-shape boundary edges of every roof cluster, (E, 2, 2) in the cloud's XY.

    Given where the scan was taken from and the LiDAR's range, edges at the edge of its
    coverage are dropped: they outline what the LiDAR could reach, not a roof.
    """
    out = []
    for k in np.unique(cluster[cluster >= 0]):
        roof = xyz[cluster == k]
        edges = alpha_boundary(thin_to_grid(roof[:, :2], p.resolution_m), p.alpha_m)
        if sensor_xyz is not None and range_max_m is not None and len(edges):
            z = float(np.median(roof[:, 2]))
            ends = np.concatenate([edges.reshape(-1, 2), np.full((2 * len(edges), 1), z)], axis=1)
            reach = np.linalg.norm(ends - np.asarray(sensor_xyz, float), axis=1).reshape(-1, 2).max(axis=1)
            edges = edges[reach < range_max_m - p.coverage_margin_m]
        out.append(edges)
    return np.concatenate(out) if out else np.zeros((0, 2, 2))


def rasterize_edges(edges: np.ndarray, resolution_m: float, margin_px: int = 4):
    """Boundary edges drawn one pixel wide (eq. 4-2's image, in Vantage's pixel frame)."""
    if not len(edges):
        raise ValueError("no roof boundary to rasterize")
    pts = edges.reshape(-1, 2)
    frame = RasterFrame.covering((*pts.min(axis=0), *pts.max(axis=0)), resolution_m, margin_px)
    img = np.zeros(frame.shape, np.uint8)
    pix = np.round(frame.to_pixel(pts) * 16).astype(np.int32).reshape(-1, 2, 2)
    cv2.polylines(img, list(pix), False, 1, lineType=cv2.LINE_8, shift=4)
    return img, frame
