"""Cloud I/O, filters, alpha-shape boundaries, rasters, and the scan simulator (thesis ch. 4)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

from gcs.sim.lidar import Drift, simulate_scan
from perception.cloud import PointCloud, read_cloud, write_cloud
from perception.contour import alpha_boundary, rasterize_edges, roof_boundaries
from perception.filters import filter_roofs
from perception.params import FilterParams
from planning.city.raster import RasterFrame, contour_image, footprint_image, map_contours
from planning.errors import InputError
from tests.conftest import DATA
from tests.planning.synthetic import box_building, city_of


def _plane(n=2000, z=10.0, tilt_deg=0.0, seed=0, size=20.0):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, size, (n, 2))
    zz = z + np.tan(np.radians(tilt_deg)) * xy[:, 0] + rng.normal(0, 0.01, n)
    return np.column_stack([xy, zz])


@pytest.mark.parametrize("suffix", [".ply", ".pcd", ".las", ".laz", ".npz", ".xyz"])
def test_cloud_round_trip(tmp_path, suffix):
    xyz = _plane(500)
    cloud = PointCloud(
        xyz, {"classification": np.full(500, 6, np.uint8)} if suffix in (".las", ".laz") else {}
    )
    path = write_cloud(tmp_path / f"c{suffix}", cloud)
    back = read_cloud(path)
    tol = 1e-3 if suffix in (".las", ".laz", ".xyz") else 1e-6
    assert len(back) == 500 and np.allclose(back.xyz, xyz, atol=tol)


def test_cloud_ascii_pcd_and_non_finite(tmp_path):
    xyz = _plane(100)
    xyz[5] = np.nan
    xyz[7, 2] = np.inf
    path = write_cloud(tmp_path / "a.pcd", PointCloud(xyz), binary=False)
    assert path.read_text(errors="ignore").find("DATA ascii") >= 0
    back = read_cloud(path)
    assert len(back) == 98 and back.dropped_non_finite == 2


@pytest.mark.parametrize(
    ("content", "suffix", "message"),
    [
        ("1 2 3\n", ".xyz", "at least 3"),
        ("1 2 3\n1 2 3\n1 2 3\n1 2 3\n", ".xyz", "degenerate"),
        ("nonsense", ".laz", "not a readable"),
        ("", ".foo", "unknown point cloud format"),
    ],
)
def test_bad_clouds(tmp_path, content, suffix, message):
    path = tmp_path / f"bad{suffix}"
    path.write_text(content)
    with pytest.raises(InputError, match=message):
        read_cloud(path)


def test_real_delft_laz_reads():
    cloud = read_cloud(DATA / "lidar" / "delft_ahn3_cropped_2.laz")
    assert len(cloud) == 208_432
    assert np.bincount(cloud.fields["classification"])[6] == 33_312


def test_filters_keep_flat_roofs_and_drop_steep_and_small():
    roof = _plane(3000, z=10)
    steep = _plane(3000, z=8, tilt_deg=80, seed=1, size=2.0) + np.array([30, 0, 0])  # 8-19 m high
    ground = _plane(3000, z=0.0, seed=2) + np.array([0, 30, 0])
    speck = _plane(30, z=12, seed=3, size=0.5) + np.array([50, 50, 0])
    rng = np.random.default_rng(4)
    foliage = rng.uniform([-2, -2, 8], [2, 2, 11], (3000, 3)) + np.array([-30, 0, 0])  # a crown's volume
    pitched = _plane(3000, z=6, tilt_deg=55, seed=5, size=8.0) + np.array([0, -30, 0])  # 6-17 m high
    cloud = np.concatenate([roof, steep, ground, speck, foliage, pitched])
    f = filter_roofs(cloud, FilterParams())
    kept = f.keep.reshape(-1)
    assert kept[:3000].mean() > 0.97  # the flat roof
    assert kept[3000:6000].mean() < 0.05  # 80 degrees is steeper than 70
    assert not kept[6000:9000].any()  # below the altitude band
    assert not kept[9000:9030].any()  # a cluster of 30 < 80 points
    assert kept[9030:12030].mean() < 0.05  # not planar: foliage
    assert kept[12030:].mean() > 0.9  # a 55-degree roof stays whole
    assert f.counts["clusters"] == 2
    # the thesis's own filter: 45 degrees, so the pitched roof goes too
    thesis = filter_roofs(cloud, FilterParams.thesis()).keep
    assert thesis[:3000].mean() > 0.97 and thesis[12030:].mean() < 0.05


def dense_rectangle(w, h, yaw_deg, step_m=0.25):
    """(the rectangle, grid points inside it every ``step_m``): a densely scanned flat roof."""
    rect = shapely.affinity.rotate(shapely.box(0, 0, w, h), yaw_deg, origin=(0, 0))
    minx, miny, maxx, maxy = rect.bounds
    g = np.mgrid[minx:maxx:step_m, miny:maxy:step_m].reshape(2, -1).T
    return rect, g[shapely.contains_xy(rect, g[:, 0], g[:, 1])]


@given(st.floats(3, 30), st.floats(3, 30), st.floats(0, 90))
def test_alpha_boundary_of_a_dense_rectangle_traces_its_outline(w, h, yaw):
    rect, pts = dense_rectangle(w, h, yaw)
    edges = alpha_boundary(pts, 2.0)
    length = np.linalg.norm(edges[:, 1] - edges[:, 0], axis=1).sum()
    # the grid sample lies up to one step inside the rectangle: compare with its own hull
    assert length == pytest.approx(shapely.multipoints(pts).convex_hull.length, rel=0.05)
    mid = edges.mean(axis=1)
    assert np.all(shapely.distance(rect.exterior, shapely.points(mid)) < 0.5)


def test_raster_frame_round_trip_and_map_contours():
    frame = RasterFrame.covering((0, 0, 10, 5), 0.1)
    xy = np.array([[0.05, 4.95], [9.95, 0.05]])
    assert np.allclose(frame.to_metric(frame.to_pixel(xy)), xy)
    city = city_of([box_building(0, 5, 5, 6, 4, 10.0)])
    contours, mframe = map_contours(city, (0, 0, 10, 10), 0.1)
    filled = footprint_image(city, mframe)
    # OpenCV fills pixels whose centres lie on the outline too: one extra row and column
    assert int(filled.sum()) == 61 * 41
    assert int(contours.sum()) == 2 * (61 + 41) - 4
    assert np.array_equal(contour_image(filled), contours)


def test_simulated_scan_and_roof_contours():
    city = city_of([box_building(0, 0, 0, 20, 14, 12.0), box_building(1, 25, 5, 12, 18, 9.0, yaw_deg=20)])
    drift = Drift(4.0, -3.0, 33.0)
    scan = simulate_scan(city, (5.0, 2.0, 25.0), drift, seed=4)
    assert 5000 < len(scan.xyz_vehicle) < 60000
    assert np.allclose(drift.to_map(scan.xyz_vehicle), scan.xyz_map)
    assert set(np.unique(scan.label)) <= {0, 1, 2} and (scan.label == 1).sum() > 1000
    f = filter_roofs(scan.xyz_vehicle, FilterParams(altitude_min_m=5, altitude_max_m=20))
    assert (scan.label[f.keep] == 1).mean() > 0.7
    edges = roof_boundaries(scan.xyz_vehicle[f.keep], f.cluster[f.keep])
    img, frame = rasterize_edges(edges, 0.1)
    assert img.sum() > 200 and frame.resolution_m == 0.1
