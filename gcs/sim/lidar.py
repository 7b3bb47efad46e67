"""A simulated downward 2D LiDAR that tilts (thesis ch. 4): ±40 degrees at 1 Hz, 30 m range.

The scan fan lies in the vehicle's across-track plane, pointing down, and nods fore and
aft through the tilt range during one scan. Rays are cast with Open3D against the city
mesh, a ground plane and clutter (trees, parked cars, roof furniture) so that filtering
has work to do. Ranges get Gaussian noise. Points are returned in the vehicle's own
local frame, which in GPS-denied flight is offset and rotated from the map frame by an
unknown drift; the truth is returned alongside for tests and benchmarks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.scan_geometry import ScanGeometry
from planning.city.mesh import TriangleMesh, city_mesh
from planning.city.model import City
from planning.geo import rotate_deg


@dataclass(frozen=True)
class LidarParams:
    tilt_range_deg: float = 40.0
    tilt_hz: float = 1.0
    scan_lines_hz: float = 40.0  # fan sweeps per second
    fan_deg: float = 180.0
    angular_step_deg: float = 0.5
    range_max_m: float = 30.0
    range_noise_m: float = 0.02
    scan_s: float = 4.0  # a hovering vehicle accumulates several tilt cycles


@dataclass(frozen=True)
class Drift:
    """Vehicle frame -> map frame: p_map = R(yaw) p_vehicle + (x_m, y_m)."""

    x_m: float = 0.0
    y_m: float = 0.0
    yaw_deg: float = 0.0

    def as_dict(self) -> dict:
        return {"x_m": round(self.x_m, 3), "y_m": round(self.y_m, 3), "yaw_deg": round(self.yaw_deg, 3)}

    def to_map(self, xyz: np.ndarray) -> np.ndarray:
        out = np.array(xyz, float)
        out[:, :2] = rotate_deg(out[:, :2], self.yaw_deg) + np.array([self.x_m, self.y_m])
        return out

    def to_vehicle(self, xyz: np.ndarray) -> np.ndarray:
        out = np.array(xyz, float)
        out[:, :2] = rotate_deg(out[:, :2] - [self.x_m, self.y_m], -self.yaw_deg)
        return out


@dataclass(frozen=True)
class Scan:
    xyz_vehicle: np.ndarray  # (N, 3) in the vehicle's frame
    xyz_map: np.ndarray  # (N, 3) truth, map frame
    drift: Drift
    hover_map_m: tuple[float, float, float]
    label: np.ndarray  # (N,) 0 ground, 1 building, 2 clutter
    geometry: ScanGeometry  # where and how it was taken, in the vehicle's frame


def box_mesh(cx, cy, z0, sx, sy, sz, yaw=0.0) -> tuple[np.ndarray, np.ndarray]:
    """A box of sx x sy x sz metres standing at (cx, cy, z0), turned ``yaw`` radians."""
    return _box(cx, cy, z0, sx, sy, sz, yaw)


def _box(cx, cy, z0, sx, sy, sz, yaw=0.0) -> tuple[np.ndarray, np.ndarray]:
    c, s = np.cos(yaw), np.sin(yaw)
    corners = np.array([[x, y, z] for z in (0, sz) for y in (-sy / 2, sy / 2) for x in (-sx / 2, sx / 2)])
    xy = corners[:, :2] @ np.array([[c, s], [-s, c]])
    v = np.column_stack([xy[:, 0] + cx, xy[:, 1] + cy, corners[:, 2] + z0])
    f = np.array(
        [
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ]
    )
    return v, f


def _crown(cx, cy, cz, radius_m, half_height_m, rng) -> tuple[np.ndarray, np.ndarray]:
    """A tree crown: an ellipsoid whose surface is pushed in and out at random, so that,
    as with real foliage, its points are rough at the scale of a normal estimate."""
    n_lat, n_lon = 10, 16
    lat = np.linspace(-np.pi / 2, np.pi / 2, n_lat)[1:-1]
    lon = np.linspace(0, 2 * np.pi, n_lon, endpoint=False)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    bump = rng.uniform(0.6, 1.25, la.shape)
    ring = np.stack(
        [
            cx + radius_m * bump * np.cos(la) * np.cos(lo),
            cy + radius_m * bump * np.cos(la) * np.sin(lo),
            cz + half_height_m * bump * np.sin(la),
        ],
        axis=-1,
    ).reshape(-1, 3)
    verts = np.vstack([ring, [[cx, cy, cz - half_height_m], [cx, cy, cz + half_height_m]]])
    bottom, top = len(ring), len(ring) + 1
    faces = []
    for i in range(n_lat - 3):
        for j in range(n_lon):
            a, b = i * n_lon + j, i * n_lon + (j + 1) % n_lon
            faces += [[a, b, b + n_lon], [a, b + n_lon, a + n_lon]]
    last = (n_lat - 3) * n_lon
    for j in range(n_lon):
        faces += [[bottom, (j + 1) % n_lon, j], [top, last + j, last + (j + 1) % n_lon]]
    return verts, np.array(faces)


def clutter_mesh(
    city: City,
    centre_xy,
    radius_m: float,
    rng: np.random.Generator,
    trees: int = 12,
    cars: int = 10,
    roof_units: int = 8,
) -> tuple[np.ndarray, np.ndarray]:
    """Trees (a rough crown over a trunk), cars on the ground, AC units on roofs near ``centre_xy``."""
    import shapely

    verts, faces = [], []

    def add(v, f):
        faces.append(f + sum(len(x) for x in verts))
        verts.append(v)

    def free_ground(n):
        out = []
        for _ in range(n * 20):
            x, y = (
                centre_xy[0] + rng.uniform(-radius_m, radius_m),
                centre_xy[1] + rng.uniform(-radius_m, radius_m),
            )
            if not len(city.tree.query(shapely.Point(x, y).buffer(2.5), predicate="intersects")):
                out.append((x, y))
            if len(out) == n:
                break
        return out

    for x, y in free_ground(trees):
        h = rng.uniform(4, 9)
        add(*_box(x, y, 0, 0.4, 0.4, h * 0.6))
        add(*_crown(x, y, h * 0.75, rng.uniform(1.2, 2.5), h * 0.25, rng))
    for x, y in free_ground(cars):
        add(*_box(x, y, 0, 4.3, 1.8, 1.5, rng.uniform(0, np.pi)))
    near = city.tree.query(shapely.Point(*centre_xy).buffer(radius_m), predicate="intersects")
    for i in rng.permutation(near)[:roof_units]:
        poly = city.footprints[i].buffer(-2.5)
        if poly.is_empty:
            continue
        minx, miny, maxx, maxy = poly.bounds
        for _ in range(20):
            x, y = rng.uniform(minx, maxx), rng.uniform(miny, maxy)
            if poly.contains(shapely.Point(x, y)):
                add(
                    *_box(
                        x,
                        y,
                        city.top_m[i],
                        rng.uniform(0.8, 1.6),
                        rng.uniform(0.8, 1.6),
                        rng.uniform(0.5, 1.2),
                    )
                )
                break
    if not verts:
        return np.zeros((0, 3)), np.zeros((0, 3), int)
    return np.concatenate(verts), np.concatenate(faces)


def simulate_scan(
    city: City,
    hover_map_m,
    drift: Drift,
    params: LidarParams = LidarParams(),
    seed: int = 0,
    mesh: TriangleMesh | None = None,
    clutter: bool = True,
    heading_deg: float | None = None,
    extra: tuple[tuple[np.ndarray, np.ndarray], ...] = (),
) -> Scan:
    """One scan from ``hover_map_m``; ``heading_deg`` is the vehicle's compass heading
    (drawn at random when None, as for a vehicle whose heading the test does not fix);
    ``extra`` are more (vertices, faces) meshes in the scene, labelled clutter."""
    import open3d as o3d

    rng = np.random.default_rng(seed)
    hover = np.asarray(hover_map_m, float)
    mesh = mesh or city_mesh(city)
    r = params.range_max_m + 5
    ground_v = np.array(
        [
            [hover[0] - 200, hover[1] - 200, 0],
            [hover[0] + 200, hover[1] - 200, 0],
            [hover[0] + 200, hover[1] + 200, 0],
            [hover[0] - 200, hover[1] + 200, 0],
        ],
        float,
    )
    parts_v = [mesh.vertices, ground_v]
    parts_f = [mesh.triangles, np.array([[0, 1, 2], [0, 2, 3]]) + len(mesh.vertices)]
    labels = [np.ones(len(mesh.triangles), int), np.zeros(2, int)]
    if clutter:
        cv, cf = clutter_mesh(city, hover[:2], r, rng)
        if len(cv):
            parts_f.append(cf + sum(len(v) for v in parts_v))
            parts_v.append(cv)
            labels.append(np.full(len(cf), 2))
    for ev, ef in extra:
        parts_f.append(np.asarray(ef) + sum(len(v) for v in parts_v))
        parts_v.append(np.asarray(ev, float))
        labels.append(np.full(len(ef), 2))
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(
        o3d.core.Tensor(np.concatenate(parts_v).astype(np.float32)),
        o3d.core.Tensor(np.concatenate(parts_f).astype(np.uint32)),
    )
    tri_label = np.concatenate(labels)
    # beam directions over one scan: lines at scan_lines_hz, tilt a sinusoid at tilt_hz
    # the scanner's lines are not phase-locked to the tilt motor: each cycle samples new tilts
    period = 1.0 / params.scan_lines_hz
    t = np.arange(0, params.scan_s, period)
    t = t + rng.uniform(0, period, len(t))
    tilt = np.radians(params.tilt_range_deg) * np.sin(2 * np.pi * params.tilt_hz * t)
    phi = np.radians(np.arange(-params.fan_deg / 2, params.fan_deg / 2 + 1e-9, params.angular_step_deg))
    th, ph = np.meshgrid(tilt, phi, indexing="ij")
    body = np.stack([-np.cos(ph) * np.sin(th), np.sin(ph), -np.cos(ph) * np.cos(th)], axis=-1).reshape(-1, 3)
    # the scanner's along-track axis, counter-clockwise from east
    heading = rng.uniform(0, 2 * np.pi) if heading_deg is None else np.radians(90.0 - heading_deg)
    c, s = np.cos(heading), np.sin(heading)
    world = body @ np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])
    rays = np.concatenate([np.broadcast_to(hover, world.shape), world], axis=1).astype(np.float32)
    hit = scene.cast_rays(o3d.core.Tensor(rays))
    dist = hit["t_hit"].numpy().astype(float)
    ok = dist <= params.range_max_m
    dist = dist[ok] + rng.normal(0, params.range_noise_m, ok.sum())
    pts_map = hover + world[ok] * dist[:, None]
    label = tri_label[hit["primitive_ids"].numpy()[ok].astype(np.int64)]
    sv = drift.to_vehicle(hover[None])[0]
    geometry = ScanGeometry(
        (float(sv[0]), float(sv[1]), float(sv[2])),
        float((np.degrees(heading) - drift.yaw_deg) % 360),
        params.tilt_range_deg,
        params.range_max_m,
    )
    return Scan(drift.to_vehicle(pts_map), pts_map, drift, tuple(hover), label, geometry)
