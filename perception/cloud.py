"""Point clouds in and out: PLY and PCD (ascii and binary, through Open3D), LAS/LAZ
(laspy with lazrs), NPZ and XYZ text.

Non-finite points are removed on reading and counted; an empty cloud, or one with no
extent (all points on a line or a spot), is a clear error naming the file.
"""

from __future__ import annotations

import warnings
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from planning.atomic_file import atomic_path
from planning.errors import InputError

MIN_POINTS = 3
MIN_EXTENT_M = 0.05
# a hovering LiDAR sees a few hundred metres at most; the grids of the roof filter and the
# outline grow with the square of the extent (one return 1,000 km off asked for 3 GB), so a
# cloud that spans more is refused before any of them is allocated
MAX_EXTENT_M = 1_000.0


@dataclass(frozen=True)
class PointCloud:
    """``xyz`` (N, 3) float64 metres in the cloud's own frame, with optional per-point fields."""

    xyz: np.ndarray
    fields: dict[str, np.ndarray] = field(default_factory=dict)
    source: str = ""
    dropped_non_finite: int = 0

    def __len__(self) -> int:
        return len(self.xyz)

    def subset(self, keep: np.ndarray) -> PointCloud:
        return PointCloud(
            self.xyz[keep], {k: v[keep] for k, v in self.fields.items()}, self.source, self.dropped_non_finite
        )


def _checked(xyz: np.ndarray, fields: dict[str, np.ndarray], source: str) -> PointCloud:
    xyz = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
    finite = np.all(np.isfinite(xyz), axis=1)
    dropped = int((~finite).sum())
    xyz = xyz[finite]
    fields = {k: np.asarray(v)[finite] for k, v in fields.items() if len(v) == len(finite)}
    if len(xyz) < MIN_POINTS:
        raise InputError(f"{source}: point cloud has {len(xyz)} finite points; at least {MIN_POINTS} needed")
    extent = xyz.max(axis=0) - xyz.min(axis=0)
    if np.sort(extent)[-2] < MIN_EXTENT_M:
        raise InputError(f"{source}: point cloud is degenerate (extent {np.round(extent, 3).tolist()} m)")
    if extent[:2].max() > MAX_EXTENT_M:
        raise InputError(
            f"{source}: point cloud spans {extent[:2].max():,.0f} m; at most {MAX_EXTENT_M:,.0f} m is read"
            " (a return far from the rest is an outlier: crop the cloud to the scan)"
        )
    return PointCloud(xyz, fields, source, dropped)


def read_cloud(path: str | Path) -> PointCloud:
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: point cloud file not found")
    suffix = path.suffix.lower()
    try:
        if suffix in (".ply", ".pcd"):
            return _read_open3d(path)
        if suffix in (".las", ".laz"):
            return _read_las(path)
        if suffix == ".npz":
            with np.load(path, allow_pickle=False) as data:
                if "xyz" not in data:
                    raise InputError(f"{path}: NPZ cloud needs an 'xyz' array of shape (N, 3)")
                fields = {k: data[k] for k in data.files if k != "xyz"}
                return _checked(data["xyz"], fields, str(path))
        if suffix in (".xyz", ".txt", ".csv"):
            delimiter = "," if suffix == ".csv" else None
            with warnings.catch_warnings():  # an empty file is refused below, in one line
                warnings.simplefilter("ignore", UserWarning)
                data = np.loadtxt(path, delimiter=delimiter, ndmin=2, comments="#")
            if data.shape[1] < 3:
                raise InputError(f"{path}: XYZ text needs at least 3 columns, found {data.shape[1]}")
            return _checked(data[:, :3], {}, str(path))
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
        raise InputError(
            f"{path}: not a readable {suffix[1:].upper()} point cloud ({exc or type(exc).__name__})"
        ) from None
    raise InputError(f"{path}: unknown point cloud format; expected .ply, .pcd, .las, .laz, .npz or .xyz")


def _read_open3d(path: Path) -> PointCloud:
    import open3d as o3d

    truncated = _truncation(path)
    if truncated:
        raise InputError(f"{path}: {truncated}")
    pcd = o3d.t.io.read_point_cloud(str(path))
    if "positions" not in pcd.point:
        raise InputError(f"{path}: no points in the file")
    xyz = pcd.point["positions"].numpy()
    fields = {k: pcd.point[k].numpy().reshape(len(xyz), -1).squeeze() for k in pcd.point if k != "positions"}
    return _checked(xyz, fields, str(path))


PLY_SIZES = {
    **dict.fromkeys(("char", "uchar", "int8", "uint8"), 1),
    **dict.fromkeys(("short", "ushort", "int16", "uint16"), 2),
    **dict.fromkeys(("int", "uint", "float", "int32", "uint32", "float32"), 4),
    **dict.fromkeys(("double", "float64"), 8),
}


def _truncation(path: Path) -> str | None:
    """Why a PLY or PCD file holds fewer points than its header declares, or None.

    Open3D reads a cut-off file into a cloud of the declared size padded with zeros and
    says so only on stderr; a landing check must not judge a roof partly made of origins.
    The header is read here for the declared count and the bytes (or lines) it implies.
    """
    data = path.read_bytes()
    stride, body = 0, "ascii"
    at = data.find(b"end_header" if path.suffix.lower() == ".ply" else b"\nDATA")
    if at < 0:
        return None
    header_end = data.find(b"\n", at + 1) + 1
    declared, sizes, counts, in_vertex = 0, [], [], False
    for raw in data[:header_end].decode("ascii", "replace").splitlines():
        w = raw.split()
        if not w:
            continue
        if w[0] == "format" and len(w) > 1:
            body = "binary" if w[1].startswith("binary") else "ascii"
        elif w[0] == "element" and len(w) == 3:
            in_vertex = w[1] == "vertex"
            if not in_vertex:
                return None  # faces or other elements: not a bare point cloud to size
            declared = int(w[2]) if w[2].isdigit() else 0
        elif w[0] == "property" and in_vertex:
            if w[1] == "list" or w[1] not in PLY_SIZES:
                return None
            stride += PLY_SIZES[w[1]]
        elif w[0] == "POINTS" and len(w) == 2 and w[1].isdigit():
            declared = int(w[1])
        elif w[0] == "SIZE":
            sizes = [int(v) for v in w[1:] if v.isdigit()]
        elif w[0] == "COUNT":
            counts = [int(v) for v in w[1:] if v.isdigit()]
        elif w[0] == "DATA" and len(w) == 2:
            if w[1] not in ("ascii", "binary"):
                return None  # binary_compressed: its size says nothing
            body = w[1]
            stride = sum(s * c for s, c in zip(sizes, counts or [1] * len(sizes), strict=False))
    if body == "binary":
        held = (len(data) - header_end) // stride if stride else declared
    else:
        held = sum(1 for line in data[header_end:].splitlines() if line.strip())
    if held < declared:
        return f"the header declares {declared} points, the file holds {held} (truncated?)"
    return None


def _read_las(path: Path) -> PointCloud:
    import laspy

    try:
        las = laspy.read(str(path))
    except (laspy.errors.LaspyException, ValueError, OSError, EOFError, RuntimeError) as exc:
        raise InputError(f"{path}: not a readable LAS/LAZ file ({exc})") from None
    xyz = np.column_stack([las.x, las.y, las.z]).astype(np.float64)
    fields = {"classification": np.asarray(las.classification), "intensity": np.asarray(las.intensity)}
    return _checked(xyz, fields, str(path))


def write_cloud(path: str | Path, cloud: PointCloud, binary: bool = True) -> Path:
    """Write ``cloud`` whole or not at all (``planning.atomic_file``), format by suffix."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".ply", ".pcd", ".las", ".laz", ".npz", ".xyz", ".txt"):
        raise InputError(f"{path}: unknown point cloud format; expected .ply, .pcd, .las, .laz, .npz or .xyz")
    with atomic_path(path) as tmp:
        if suffix in (".ply", ".pcd"):
            import open3d as o3d

            pcd = o3d.t.geometry.PointCloud(o3d.core.Tensor(cloud.xyz.astype(np.float64)))
            for k, v in cloud.fields.items():
                pcd.point[k] = o3d.core.Tensor(np.asarray(v).reshape(len(cloud), -1).astype(np.float32))
            if not o3d.t.io.write_point_cloud(str(tmp), pcd, write_ascii=not binary):
                raise InputError(f"{path}: could not write the point cloud")
        elif suffix in (".las", ".laz"):
            import laspy

            header = laspy.LasHeader(point_format=1, version="1.2")
            header.offsets = cloud.xyz.min(axis=0)
            header.scales = np.array([0.001, 0.001, 0.001])
            las = laspy.LasData(header)
            las.x, las.y, las.z = cloud.xyz.T
            if "classification" in cloud.fields:
                las.classification = cloud.fields["classification"].astype(np.uint8)
            las.write(str(tmp))
        elif suffix == ".npz":
            np.savez_compressed(tmp, xyz=cloud.xyz, **cloud.fields)
        else:
            np.savetxt(tmp, cloud.xyz, fmt="%.4f")
    return path
