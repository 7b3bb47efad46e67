"""Point-cloud filtering before roof extraction (thesis sec. 4.3), with Open3D and scipy.

1. altitude band;
2. thinning to one point per ``voxel_m`` cube (the centroid), so that the cost of what
   follows grows with the scanned area, not with the LiDAR's point rate: a million-point
   scan of a hover spot has a few tens of thousands of occupied 0.15 m voxels;
3. slope: PCA over the k nearest neighbours within a radius (Open3D's k-d tree and
   covariances), keeping voxels whose local plane is within ``slope_max_deg`` of
   horizontal (the z component of the normal, as eq. 4-10 has it; eq. 4-1's |a| is an
   erratum) and planar enough to be a roof rather than foliage;
4. Euclidean clustering at ``cluster_distance_m`` as connected components of an occupancy
   grid with that cell (``scipy.ndimage.label``, 26-connectivity). This is the grid
   version of single-linkage clustering: two points a cell apart always join, points more
   than two cells apart never do. It replaces DBSCAN, which took 8.5 s of a 9 s check at
   a million points; clusters under ``cluster_min_points`` scan points are dropped.

Every verdict is made per voxel and handed back to the points in it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from perception.params import FilterParams
from planning.columns import column_max, column_min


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


def altitude_mask(xyz: np.ndarray, p: FilterParams, ground_z_m: float = 0.0) -> np.ndarray:
    """The points in the band: ``ground_z_m`` is what it is measured from (0: the frame's z)."""
    z = xyz[:, 2] - ground_z_m
    return (z > p.altitude_min_m) & (z < p.altitude_max_m)


def voxel_index(xyz: np.ndarray, cell_m: float) -> tuple[np.ndarray, np.ndarray]:
    """(voxel of each point (N,), integer cell coordinates of each voxel (V, 3))."""
    cells = np.floor(xyz / cell_m).astype(np.int64)
    lo = column_min(cells)
    c = cells - lo
    dims = column_max(c) + 1
    key = (c[:, 0] * dims[1] + c[:, 1]) * dims[2] + c[:, 2]
    uniq, inverse = np.unique(key, return_inverse=True)
    coords = np.column_stack([uniq // (dims[1] * dims[2]), (uniq // dims[2]) % dims[1], uniq % dims[2]])
    return inverse.ravel(), coords + lo


def voxel_centroids(xyz: np.ndarray, inverse: np.ndarray, n_voxels: int) -> np.ndarray:
    counts = np.bincount(inverse, minlength=n_voxels).astype(float)
    return np.column_stack([np.bincount(inverse, xyz[:, k], n_voxels) for k in range(3)]) / counts[:, None]


def slope_mask(xyz: np.ndarray, p: FilterParams) -> np.ndarray:
    """True where the local surface (PCA over k neighbours within a radius) is flatter than
    ``slope_max_deg`` and planar: its surface variation, the smallest eigenvalue over
    their sum, is under ``planarity_max``. Roofs are planar (0.003 median on the Delft
    AHN3 buildings), foliage is not (0.13 median on its unclassified points)."""
    import open3d as o3d

    if len(xyz) < 3:
        return np.zeros(len(xyz), bool)
    pcd = _o3d_cloud(xyz)
    search = o3d.geometry.KDTreeSearchParamHybrid(radius=p.normal_radius_m, max_nn=p.normal_neighbours)
    pcd.estimate_covariances(search)
    # Open3D takes the normals from the covariances it holds (no second neighbour search),
    # 6x faster than numpy's batched eigh; the smallest eigenvalue is then the Rayleigh
    # quotient of the normal, and the eigenvalues' sum the trace
    pcd.estimate_normals(search)
    cov, normal = np.asarray(pcd.covariances), np.asarray(pcd.normals)
    smallest = np.einsum("ni,nij,nj->n", normal, cov, normal)
    variation = smallest / np.maximum(np.trace(cov, axis1=1, axis2=2), 1e-12)
    return (np.abs(normal[:, 2]) >= np.cos(np.radians(p.slope_max_deg))) & (variation <= p.planarity_max)


def grid_clusters(xyz: np.ndarray, cell_m: float) -> np.ndarray:
    """Connected-component label (0..K-1) of each point on a ``cell_m`` occupancy grid."""
    if not len(xyz):
        return np.zeros(0, int)
    cells = np.floor(xyz / cell_m).astype(np.int64)
    cells -= column_min(cells)
    grid = np.zeros(tuple(int(v) + 1 for v in column_max(cells)), bool)
    grid[tuple(cells.T)] = True
    labels, _ = ndimage.label(grid, structure=np.ones((3, 3, 3), bool))
    return labels[tuple(cells.T)] - 1


def filter_roofs(
    xyz: np.ndarray, p: FilterParams = FilterParams(), in_band: np.ndarray | None = None
) -> FilterResult:
    """``in_band``: ``altitude_mask(xyz, p, ground)``, when the caller has it already
    (without it, the band is in the cloud's frame)."""
    n = len(xyz)
    alt = altitude_mask(xyz, p) if in_band is None else in_band
    idx = np.flatnonzero(alt)
    cluster = np.full(n, -1)
    counts = {"input": n, "after_altitude": len(idx)}
    if len(idx):
        inverse, _ = voxel_index(xyz[idx], p.voxel_m)
        n_vox = int(inverse.max()) + 1
        centres = voxel_centroids(xyz[idx], inverse, n_vox)
        flat_vox = slope_mask(centres, p)
        flat = flat_vox[inverse]
        counts["voxels"] = n_vox
        counts["after_slope"] = int(flat.sum())
        labels_vox = np.full(n_vox, -1)
        labels_vox[flat_vox] = grid_clusters(centres[flat_vox], p.cluster_distance_m)
        labels = labels_vox[inverse]
        sizes = np.bincount(labels[labels >= 0]) if (labels >= 0).any() else np.zeros(0, int)
        big = sizes >= p.cluster_min_points
        remap = np.full(len(sizes) + 1, -1)
        remap[:-1][big] = np.arange(big.sum())
        cluster[idx] = remap[labels]  # label -1 reads remap[-1] == -1
    else:
        counts.update(voxels=0, after_slope=0)
    keep = cluster >= 0
    counts["after_clustering"] = int(keep.sum())
    counts["clusters"] = int(cluster.max() + 1) if keep.any() else 0
    return FilterResult(keep, cluster, counts)
