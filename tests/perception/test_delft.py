"""End to end on real airborne LiDAR (AHN3, Delft) against the BGT footprints of the block.

A scan-sized patch around a building is turned and shifted by an unknown drift; the
check must place it back in the map (within the issue's 1 m / 2 degree bound for an
accepted match) and must refuse to land on the steep Dutch roof.
"""

from __future__ import annotations

import numpy as np
import pytest

from gcs.sim.lidar import Drift
from perception.cloud import read_cloud
from perception.landing import LandingParams, vet_zone
from perception.params import FilterParams
from perception.pipeline import LandingCheckParams, check_landing
from planning.city import load_city
from planning.geo import ProjectedToLocal, wrap_deg
from tests.conftest import DATA


@pytest.fixture(scope="module")
def delft():
    city = load_city(DATA / "city3d" / "delft_bgt_buildings.geojson")
    cloud = read_cloud(DATA / "lidar" / "delft_ahn3_cropped_2.laz")
    xyz = ProjectedToLocal("EPSG:28992", frame=city.frame).to_local(*cloud.xyz.T)
    return city, xyz


def test_delft_patches_are_localized_and_pitched_roofs_refused(delft):
    """Eight patches around buildings, each turned and shifted by a seeded drift: none may
    be accepted at a wrong pose, most must be found, and no steep roof may pass."""
    city, xyz = delft
    inside = [
        i
        for i, b in enumerate(city.buildings)
        if xyz[:, 0].min() + 25 < b.footprint.centroid.x < xyz[:, 0].max() - 25
        and xyz[:, 1].min() + 25 < b.footprint.centroid.y < xyz[:, 1].max() - 25
    ]
    found = 0
    for seed in range(8):
        rng = np.random.default_rng(seed)
        b = city.buildings[inside[rng.integers(len(inside))]]
        centre = np.array([b.footprint.centroid.x, b.footprint.centroid.y])
        patch = xyz[np.hypot(*(xyz[:, :2] - centre).T) < 25]
        drift = Drift(rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(0, 360))
        zone = centre + 1.5 * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])  # 3 m x 3 m
        prior = centre + rng.uniform(-7, 7, 2)
        params = LandingCheckParams(filters=FilterParams(altitude_min_m=2.0, altitude_max_m=20.0))
        report = check_landing(drift.to_vehicle(patch), city, [zone], prior, params=params)
        m = report.match
        if m is None or not m.accepted:
            continue
        est = m.to_map(drift.to_vehicle(np.array([[*centre, 0.0]]))[:, :2])[0]
        err_m, err_deg = np.hypot(*(est - centre)), abs(wrap_deg(m.yaw_deg - drift.yaw_deg))
        assert err_m < 1.0 and err_deg < 2.0, f"seed {seed}: accepted {err_m:.2f} m, {err_deg:.2f} deg off"
        found += 1
        # the verdict is the one the true transform gives
        truth = vet_zone(
            drift.to_vehicle(patch),
            drift.to_vehicle(np.column_stack([zone, np.zeros(4)]))[:, :2],
            LandingParams(),
        )
        assert report.land == truth.feasible, f"seed {seed}: {report.reason} / truth {truth.reason}"
        if report.zones[0].inclination_deg > 20:
            assert not report.land
    assert found >= 6, f"only {found} of 8 Delft patches localized"


def land_check_on_bgt(cloud_path, zone: str, prior: str, *options: str) -> int:
    """``vantage land-check`` of a cloud against the bundled BGT footprints; its exit code."""
    from gcs.cli import main

    bgt = DATA / "city3d" / "delft_bgt_buildings.geojson"
    return main(
        ["land-check", str(cloud_path), "--map", str(bgt), "--zone", zone, "--prior", prior, *options]
    )


def test_land_check_cli_on_a_delft_patch(delft, tmp_path, capsys):
    import json

    from perception.cloud import PointCloud, write_cloud

    city, xyz = delft
    centre = np.array([96.0, -66.0])  # a flat-roofed block with pitched neighbours
    patch = xyz[np.hypot(*(xyz[:, :2] - centre).T) < 25]
    cloud_path = write_cloud(tmp_path / "scan.ply", PointCloud(Drift(12, -8, 63).to_vehicle(patch)))
    to_rd = ProjectedToLocal("EPSG:28992", frame=city.frame)
    x, y, _ = to_rd.from_local(np.array([[*centre, 0.0]]))[0]
    zone = f"{x - 1.5},{y - 1.5};{x + 1.5},{y - 1.5};{x + 1.5},{y + 1.5};{x - 1.5},{y + 1.5}"
    png = tmp_path / "check.png"
    code = land_check_on_bgt(cloud_path, zone, f"{x + 5},{y - 4}", "--json", "--png", str(png))
    out = json.loads(capsys.readouterr().out)
    assert code == 3 and out["land"] is False  # never "land" on this patch: canal, trees, steep roofs
    assert {"match", "zones", "best_zone", "timing_s"} <= set(out)
    assert {"x_m", "y_m", "yaw_deg", "r_pa", "r_fspd", "accepted"} <= set(out["match"])
    assert {"corners_cloud", "inclination_deg", "roughness_mm", "feasible"} <= set(out["zones"][0])
    assert png.stat().st_size > 20_000


def test_delft_corners_on_the_3d_model_are_localized_tightly():
    """With the LoD1 model (roof heights), the eaves' overhang and the vehicle's position
    in its own frame, patches over roof corners come back within 0.5 m and 1 degree."""
    from perception.params import ContourParams
    from perception.pipeline import localize
    from perception.scan_geometry import ScanGeometry

    city = load_city(DATA / "city3d" / "delft_3dfier_lod1.city.json")
    cloud = read_cloud(DATA / "lidar" / "delft_ahn3_cropped_2.laz")
    xyz = ProjectedToLocal("EPSG:28992", frame=city.frame).to_local(*cloud.xyz.T)
    lo, hi = xyz[:, :2].min(axis=0) + 25, xyz[:, :2].max(axis=0) - 25
    params = LandingCheckParams(
        filters=FilterParams(altitude_min_m=2.0, altitude_max_m=20.0),
        contour=ContourParams(map_overhang_m=0.27),
    )
    errors = []
    for seed in range(6):
        rng = np.random.default_rng(100 + seed)
        while True:  # a corner, 2 m inside, of a roof inside the surveyed strip
            b = city.buildings[rng.integers(len(city.buildings))]
            inner = b.footprint.buffer(-2.0, join_style="mitre")
            if inner.geom_type == "Polygon" and inner.area > 20:
                corner = np.asarray(inner.exterior.coords)[rng.integers(len(inner.exterior.coords) - 1)]
                if np.all(lo < corner) and np.all(corner < hi):
                    break
        hover = np.array([*corner, b.top_m + 15.0])
        patch = xyz[np.hypot(*(xyz[:, :2] - corner).T) < 25]
        drift = Drift(rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(0, 360))
        sensor = ScanGeometry(tuple(drift.to_vehicle(hover[None])[0]))
        prior = corner + rng.uniform(-7, 7, 2)
        m = localize(drift.to_vehicle(patch), city, prior, sensor, params).match
        if m is None or not m.accepted:
            continue
        err_m = float(np.hypot(*(m.to_map(sensor.xy[None])[0] - corner)))
        err_deg = abs(wrap_deg(m.yaw_deg - drift.yaw_deg))
        assert err_m < 1.0 and err_deg < 2.0, f"seed {seed}: accepted {err_m:.2f} m, {err_deg:.2f} deg off"
        errors.append((err_m, err_deg))
    assert len(errors) >= 5, f"only {len(errors)} of 6 corners localized"
    assert max(e for e, _ in errors) < 0.5 and max(d for _, d in errors) < 1.0, errors
