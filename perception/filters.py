"""Point-cloud filtering before roof extraction (thesis sec. 4.3), with Open3D.

1. altitude band; 2. slope: PCA normals over the k nearest neighbours (Open3D's k-d
tree), keeping points whose local plane is within ``slope_max_deg`` of horizontal (the
z component of the normal, as eq. 4-10 has it; eq. 4-1's |a| is an erratum);
3. Euclidean clustering (Open3D's DBSCAN with min_points 1 is single-linkage clustering
at ``cluster_distance_m``), dropping clusters under ``cluster_min_points``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.params import FilterParams


@dataclass(frozen=True)
class FilterResult:
    keep: np.ndarray  # (N,) bool over the input cloud
    cluster: np.ndarray  # (N,) int, -1 where not kept
    counts: dict[str, int]


def _o3d_cloud(xyz: np.ndarray):
    import open3d as o3d

    pcd = o3d.geometry.PointCloud()
    pcd.points = o3d.utility.Vector3dVector(xyz)
    return pcd


def altitude_mask(xyz: np.ndarray, p: FilterParams) -> np.ndarray:
    return (xyz[:, 2] > p.altitude_min_m) & (xyz[:, 2] < p.altitude_max_m)


def slope_mask(xyz: np.ndarray, p: FilterParams) -> np.ndarray:
    """True where the local plane (PCA over k neighbours) is flatter than ``slope_max_deg``."""
    import open3d as o3d

    if len(xyz) < 3:
        return np.zeros(len(xyz), bool)
    pcd = _o3d_cloud(xyz)
    pcd.estimate_normals(
        o3d.geometry.KDTreeSearchParamHybrid(radius=p.normal_radius_m, max_nn=p.normal_neighbours)
    )
    normals = np.asarray(pcd.normals)
    return np.abs(normals[:, 2]) >= np.cos(np.radians(p.slope_max_deg))


def euclidean_clusters(xyz: np.ndarray, p: FilterParams) -> np.ndarray:
    """Cluster label per point (-1 for clusters smaller than ``cluster_min_points``)."""
    if not len(xyz):
        return np.zeros(0, int)
    labels = np.asarray(_o3d_cloud(xyz).cluster_dbscan(eps=p.cluster_distance_m, min_points=1))
    sizes = np.bincount(labels[labels >= 0]) if (labels >= 0).any() else np.zeros(0, int)
    big = sizes >= p.cluster_min_points
    remap = np.full(len(sizes), -1)
    remap[big] = np.arange(big.sum())
    return np.where(labels >= 0, remap[np.maximum(labels, 0)], -1)


def filter_roofs(xyz: np.ndarray, p: FilterParams = FilterParams()) -> FilterResult:
    n = len(xyz)
    alt = altitude_mask(xyz, p)
    idx = np.flatnonzero(alt)
    flat = slope_mask(xyz[idx], p)
    idx = idx[flat]
    labels = euclidean_clusters(xyz[idx], p)
    cluster = np.full(n, -1)
    cluster[idx] = labels
    keep = cluster >= 0
    counts = {
        "input": n,
        "after_altitude": int(alt.sum()),
        "after_slope": len(idx),
        "after_clustering": int(keep.sum()),
        "clusters": int(labels.max() + 1) if len(labels) else 0,
    }
    return FilterResult(keep, cluster, counts)
