"""Roof boundaries from filtered roof points (thesis sec. 4.4): alpha shape and raster.

The alpha shape keeps the Delaunay triangles of the XY-projected points whose
circumradius is under alpha_h; its boundary is every edge that only one kept triangle
has. Written here (on OpenCV's Delaunay, ``perception.delaunay``) because no maintained
library offers a vectorized 2D alpha-shape boundary; Open3D's alpha shapes are 3D
surface meshes.
Points are first thinned to one per ``thin_cell_m`` square (kept points keep their
measured positions), which keeps the triangulation cheap at a million points.
"""

from __future__ import annotations

import cv2
import numpy as np

from perception.delaunay import delaunay_triangles
from perception.height_grid import HeightGrid
from perception.params import ContourParams
from perception.scan_geometry import ScanGeometry
from perception.shadow_rays import on_shadow_rays
from planning.city.raster import RasterFrame
from planning.columns import column_max, column_min, row_norm


def thin_to_grid(xy: np.ndarray, cell_m: float) -> np.ndarray:
    """One point (the first) per ``cell_m`` square."""
    cells = np.floor(xy / cell_m).astype(np.int64)
    cells -= column_min(cells)
    key = cells[:, 0] * (cells[:, 1].max() + 1) + cells[:, 1]
    _, first = np.unique(key, return_index=True)
    return xy[np.sort(first)]


def _length(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    return np.sqrt(dx * dx + dy * dy)  # np.linalg.norm's arithmetic, so the same alpha shape


def alpha_boundary(xy: np.ndarray, alpha_m: float) -> np.ndarray:
    """Boundary edges (E, 2, 2) of the alpha shape of 2D points, each directed with the
    shape on its left (outer outlines run counter-clockwise, holes clockwise)."""
    s = delaunay_triangles(xy)
    if not len(s):
        return np.zeros((0, 2, 2))
    x, y = xy[:, 0].copy(), xy[:, 1].copy()  # numpy gathers single columns faster than pairs
    ax, ay, bx, by, cx, cy = x[s[:, 0]], y[s[:, 0]], x[s[:, 1]], y[s[:, 1]], x[s[:, 2]], y[s[:, 2]]
    la, lb, lc = _length(bx - cx, by - cy), _length(ax - cx, ay - cy), _length(ax - bx, ay - by)
    cross = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    with np.errstate(divide="ignore", invalid="ignore"):
        circumradius = la * lb * lc / (2 * np.abs(cross))
    keep = circumradius < alpha_m
    kept = s[keep]
    if not len(kept):
        return np.zeros((0, 2, 2))
    ccw = cross[keep] > 0
    kept = np.where(ccw[:, None], kept, kept[:, [0, 2, 1]])  # every kept triangle counter-clockwise
    directed = np.concatenate([kept[:, [0, 1]], kept[:, [1, 2]], kept[:, [2, 0]]])
    lo, hi = directed.min(axis=1), directed.max(axis=1)
    _, first, counts = np.unique(lo * len(xy) + hi, return_index=True, return_counts=True)
    boundary = directed[first[counts == 1]]  # a CCW triangle has its inside on each edge's left
    return np.stack([xy[boundary[:, 0]], xy[boundary[:, 1]]], axis=1)


def real_edges(
    edges: np.ndarray,
    roof_z_m: float,
    grid: HeightGrid | None,
    ground_z_m: float,
    geometry: ScanGeometry | None,
    p: ContourParams,
) -> np.ndarray:
    """True for edges where the roof really ends, not the scan.

    Beyond a real edge the LiDAR saw the surface drop or rise by ``edge_step_m`` (seen
    from the sensor, a roof hides the ground behind it for d * roof height / sensor height
    over the roof, so the probe reaches past that shadow). Where the scan's field of
    regard is known, an edge whose outside the beams swept but found nothing is real too
    (the drop went out of range), unless it lies on a ray from the sensor
    (``perception.shadow_rays``: the edge of a region the scan lost), and an edge whose
    outside no beam reached is not.
    Without a field of regard, an edge near the maximum range is not. Nor, given where
    the sensor was, is the edge of a taller neighbour's shadow on the roof
    (``_in_a_taller_shadow``).
    """
    if grid is None:
        return np.ones(len(edges), bool)
    mid = edges.mean(axis=1)
    d = edges[:, 1] - edges[:, 0]
    normal = np.column_stack([d[:, 1], -d[:, 0]]) / np.maximum(row_norm(d), 1e-9)[:, None]
    reach = np.full(len(edges), p.probe_m)
    if geometry is not None:
        above = max(float(geometry.sensor_xyz[2]) - roof_z_m, 1.0)
        shadow = np.hypot(*(mid - geometry.xy).T) * max(roof_z_m - ground_z_m, 0.0) / above
        reach = reach + np.minimum(shadow, p.shadow_max_m)
    steps = np.arange(p.probe_step_m, p.probe_m + p.shadow_max_m + 1e-9, p.probe_step_m)
    probes = mid[:, None, :] + normal[:, None, :] * steps[None, :, None]
    z_lo, z_hi = grid.at(probes)
    within = steps[None, :] <= reach[:, None]
    stepped = (((z_lo < roof_z_m - p.edge_step_m) | (z_hi > roof_z_m + p.edge_step_m)) & within).any(axis=1)
    if geometry is None:
        return stepped
    shadowed = _in_a_taller_shadow(mid, normal, steps, z_lo, z_hi, roof_z_m, geometry, p)
    outside = np.column_stack([mid + normal * p.probe_step_m, np.full(len(mid), roof_z_m)])
    swept = geometry.covers(outside, p.coverage_margin_m)
    if geometry.yaw_deg is None:
        return stepped & swept & ~shadowed
    nothing = ~(np.isfinite(z_lo) & within).any(axis=1)
    if p.drop_shadow_rays:  # nothing beyond an edge along a ray from the sensor: a shadow's edge
        nothing &= ~on_shadow_rays(edges, geometry.xy)
    return swept & (stepped | nothing) & ~shadowed


def _in_a_taller_shadow(mid, normal, steps, z_lo, z_hi, roof_z_m, geometry: ScanGeometry, p: ContourParams):
    """True for edges that face the sensor, beyond which the first surface seen is taller
    and lies past an unseen gap no longer than the shadow it casts on the roof: the roof
    goes on under the neighbour (the sensor looked over it), and the edge is the shadow's,
    metres off the roof's (a Helsinki scan fitted 2.5 degrees off on one). A taller wall
    facing the sensor is seen at its foot, within ``shadow_gap_m``."""
    seen = np.isfinite(z_lo)
    any_seen = seen.any(axis=1)
    first = np.argmax(seen, axis=1)
    gap = steps[first]
    z_first = np.where(any_seen, z_hi[np.arange(len(mid)), first], roof_z_m)  # (unseen: no shadow)
    occluder = mid + normal * gap[:, None]
    over = np.maximum(float(geometry.sensor_xyz[2]) - z_first, 0.1)
    cast = np.hypot(*(occluder - geometry.xy).T) * (z_first - roof_z_m) / over
    toward = np.einsum("ij,ij->i", normal, geometry.xy - mid) > 0
    return (
        any_seen
        & toward
        & (z_first > roof_z_m + p.edge_step_m)
        & (gap > p.shadow_gap_m)
        & (gap <= cast + p.probe_m)
    )


def roof_boundaries(
    xyz: np.ndarray,
    cluster: np.ndarray,
    p: ContourParams = ContourParams(),
    geometry: ScanGeometry | None = None,
    scan_xyz: np.ndarray | None = None,
    grid: HeightGrid | None = None,
) -> np.ndarray:
    """Alpha-shape boundary edges of every roof cluster, (E, 2, 2) in the cloud's XY, each
    directed with its roof on the left. Given the whole scan (and, better, how it was
    taken), edges where the scan rather than the roof ends are dropped (``real_edges``).
    """
    if grid is None and scan_xyz is not None and len(scan_xyz):
        grid = HeightGrid(scan_xyz, p.probe_cell_m)
    ground_z = grid.ground_z_m if grid is not None else 0.0
    out = []
    for k in np.unique(cluster[cluster >= 0]):
        roof = xyz[cluster == k]
        edges = alpha_boundary(thin_to_grid(roof[:, :2], p.thin_cell_m), p.alpha_m)
        if len(edges):
            out.append(edges[real_edges(edges, float(np.median(roof[:, 2])), grid, ground_z, geometry, p)])
    return np.concatenate(out) if out else np.zeros((0, 2, 2))


def rasterize_edges(edges: np.ndarray, resolution_m: float, margin_px: int = 4):
    """Boundary edges drawn one pixel wide (eq. 4-2's image, in Vantage's pixel frame)."""
    if not len(edges):
        raise ValueError("no roof boundary to rasterize")
    pts = edges.reshape(-1, 2)
    frame = RasterFrame.covering((*column_min(pts), *column_max(pts)), resolution_m, margin_px)
    img = np.zeros(frame.shape, np.uint8)
    pix = np.round(frame.to_pixel(pts) * 16).astype(np.int32).reshape(-1, 2, 2)
    cv2.polylines(img, list(pix), False, 1, lineType=cv2.LINE_8, shift=4)
    return img, frame
