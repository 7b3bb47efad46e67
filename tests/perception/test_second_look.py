"""A second look: the vehicle turns in the hover and scans again, and the two scans are
localized as one cloud whose field of regard is the union of the two sweeps."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.sim.lidar import Drift, simulate_scan
from perception.params import FilterParams
from perception.pipeline import LandingCheckParams, localize
from perception.scan_geometry import ScanGeometry
from planning.errors import InputError
from planning.geo import wrap_deg
from tests.planning.synthetic import box_building, city_of


def test_a_long_roof_seen_along_then_across_localizes_only_from_both_scans():
    # a 40 x 14 m roof, the vehicle 15 m over it, 6 m east of its middle: sweeping along the
    # roof, the fan's strip (+-12.6 m along the track) sees two parallel walls and neither
    # end; turned 90 degrees, the fan (26 m across) reaches both ends
    city = city_of([box_building(0, 0, 0, 40, 14, 12.0)])
    drift = Drift(13.0, -7.0, 37.0)
    hover = np.array([6.0, 1.0, 27.0])
    along = simulate_scan(city, hover, drift, seed=1, heading_deg=90.0)
    across = simulate_scan(city, hover, drift, seed=2, heading_deg=0.0)
    params = LandingCheckParams(filters=FilterParams(altitude_min_m=3.0, altitude_max_m=26.0))
    prior = hover[:2] + np.array([1.0, -1.0])

    first = localize(along.xyz_vehicle, city, prior, along.geometry, params).match
    assert not first.accepted and "does not pin the pose" in first.reason

    both = ScanGeometry.merged([along.geometry, across.geometry])
    assert both.also_yaw_deg == (across.geometry.yaw_deg,)
    m = localize(np.vstack([along.xyz_vehicle, across.xyz_vehicle]), city, prior, both, params).match
    assert m.accepted, m.reason
    est = m.to_map(both.xy[None])[0]
    assert np.hypot(*(est - hover[:2])) < 0.3
    assert abs(wrap_deg(m.yaw_deg - drift.yaw_deg)) < 0.5


def test_merged_field_of_regard_is_the_union_of_the_sweeps():
    a = ScanGeometry((0.0, 0.0, 20.0), yaw_deg=0.0)
    b = ScanGeometry((0.2, -0.1, 20.0), yaw_deg=90.0)
    both = ScanGeometry.merged([a, b])
    east, north = np.array([[15.0, 0.0, 0.0]]), np.array([[0.0, 15.0, 0.0]])  # 37 deg off nadir
    far_east, far_north = np.array([[18.0, 0.0, 0.0]]), np.array([[0.0, 18.0, 0.0]])  # 42 deg
    # a nods along x: 42 deg east is past its nod, north is across its fan; b the other way
    assert a.covers(east)[0] and not a.covers(far_east)[0] and a.covers(far_north)[0]
    assert b.covers(far_east)[0] and not b.covers(far_north)[0] and b.covers(north)[0]
    assert both.covers(far_east)[0] and both.covers(far_north)[0]
    assert np.allclose(both.sensor_xyz, (0.1, -0.05, 20.0))


def test_scans_from_different_spots_or_scanners_do_not_merge():
    a = ScanGeometry((0.0, 0.0, 20.0), yaw_deg=0.0)
    with pytest.raises(InputError, match="moved between them"):
        ScanGeometry.merged([a, ScanGeometry((3.0, 0.0, 20.0), yaw_deg=90.0)])
    with pytest.raises(InputError, match="different tilt"):
        ScanGeometry.merged([a, ScanGeometry((0.0, 0.0, 20.0), yaw_deg=90.0, tilt_max_deg=30.0)])
    with pytest.raises(InputError, match="no scans"):
        ScanGeometry.merged([])
    # a sweep of unknown heading leaves the merged field of regard unknown, not half-known
    assert ScanGeometry.merged([a, ScanGeometry((0.0, 0.0, 20.0))]).yaw_deg is None


def test_land_check_cli_merges_two_scans_from_one_hover(tmp_path, capsys):
    import json

    from gcs.cli import main
    from perception.cloud import PointCloud, write_cloud
    from planning.city import load_city
    from tests.conftest import DATA

    singapore = DATA / "osm" / "singapore_cbd_buildings.geojson"
    city = load_city(singapore)
    # 2 m inside a corner of a 12 m roof: one sweep holds the pose along a wall by 1.8 m
    # of outline; turned 90 degrees, the second sweep pins it
    hover, drift = np.array([-38.9, -65.7, 27.0]), Drift(12.0, -8.0, 63.0)
    scans = [simulate_scan(city, hover, drift, seed=s, heading_deg=h) for s, h in ((3, 30.0), (4, 120.0))]
    files = [
        str(write_cloud(tmp_path / f"scan{k}.ply", PointCloud(s.xyz_vehicle))) for k, s in enumerate(scans)
    ]
    # (--sensor=X,... : a value that starts with a minus sign is not an option)
    sensors = [
        "--sensor=" + ",".join(f"{v:.3f}" for v in (*s.geometry.sensor_xyz, s.geometry.yaw_deg))
        for s in scans
    ]
    x, y = hover[:2]
    zone = f"{x - 0.75},{y - 0.75};{x + 0.75},{y - 0.75};{x + 0.75},{y + 0.75};{x - 0.75},{y + 0.75}"
    common = ["--map", str(singapore), f"--zone={zone}", f"--prior={x + 2},{y - 2}", "--json"]

    def check(clouds, sensor_args):
        code = main(["land-check", *clouds, *common, *sensor_args])
        return code, json.loads(capsys.readouterr().out) if code != 2 else None

    _, one = check(files[:1], sensors[:1])
    assert not one["match"]["accepted"] and "does not pin the pose" in one["match"]["reason"]
    _, two = check(files, sensors)
    assert two["match"]["accepted"], two["match"]["reason"]
    assert two["cloud"]["points"] == sum(len(s.xyz_vehicle) for s in scans) and two["cloud"]["file"] == files
    code, _ = check(files, sensors[:1])
    assert code == 2 and "one --sensor per cloud: 2 clouds, 1 --sensor" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--search-radius-m", "1e5"], "argument --search-radius-m: '1e5': expected 0.5..500 m"),
        (["--zone=-40,-66;-38,-64;-38,-66;-40,-64"], "landing zone 1: its corners cross"),
    ],
)
def test_land_check_refuses_what_it_cannot_check_in_one_line(tmp_path, capsys, extra, message):
    from gcs.cli import main
    from perception.cloud import PointCloud, write_cloud
    from tests.conftest import DATA

    cloud = write_cloud(tmp_path / "scan.npz", PointCloud(np.random.default_rng(0).uniform(0, 9, (100, 3))))
    argv = ["land-check", str(cloud), "--map", str(DATA / "osm" / "singapore_cbd_buildings.geojson")]
    argv += ["--zone=-40,-66;-38,-66;-38,-64;-40,-64", "--prior=-39,-65", *extra]
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own refusal
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err
