"""One frame in, the same frame out: the land-check's match in the map's own CRS."""

from __future__ import annotations

import json

import numpy as np
import pytest
from pyproj import CRS, Proj

from perception.match_result import MatchResult
from planning.city import load_city
from planning.geo import LocalFrame, rotate_deg, wrap_deg
from planning.map_frame import MapFrame
from tests.conftest import DATA

DELFT = LocalFrame(52.0118, 4.3667)
RD = MapFrame(DELFT, "EPSG:28992")


def test_a_match_carried_into_rd_maps_every_point_where_the_local_one_does():
    local = MatchResult(12.0, -31.0, 63.0, 0.9, 0.5, True, 1.0, 1.0, scale=1.02)
    probe = np.random.default_rng(0).uniform(-30, 30, (200, 2))
    rd = local.expressed(RD.from_local, probe)
    # the printed transform, applied by hand as the README writes it
    by_hand = rd.scale * rotate_deg(probe, rd.yaw_deg) + [rd.x_m, rd.y_m]
    assert np.abs(by_hand - RD.from_local(local.to_map(probe))).max() < 1e-3
    # beyond the probe too (a zone a few metres past the outline)
    far = np.random.default_rng(1).uniform(-60, 60, (50, 2))
    assert np.abs(rd.to_map(far) - RD.from_local(local.to_map(far))).max() < 2e-3
    # the heading moved by the grid's convergence, the scale by RD's scale factor
    factors = Proj(CRS("EPSG:28992")).get_factors(DELFT.origin_lon_deg, DELFT.origin_lat_deg)
    turn = wrap_deg(rd.yaw_deg - local.yaw_deg)
    assert abs(abs(turn) - abs(factors.meridian_convergence)) < 0.01 and abs(turn) > 0.7
    assert rd.scale / local.scale == pytest.approx(
        factors.meridional_scale, abs=1e-5
    )  # (and the datum shift's)
    # the verdict and its evidence are the match's own
    assert (rd.accepted, rd.r_pa, rd.r_fspd) == (local.accepted, local.r_pa, local.r_fspd)


def test_without_a_crs_the_local_frame_is_the_map_frame_and_its_origin_is_named():
    frame = MapFrame.of(load_city(DATA / "osm" / "moscow_danilovsky.osm"))
    assert frame.crs is None
    xy = np.array([[10.0, -20.0]])
    assert np.array_equal(frame.to_local(xy), xy) and np.array_equal(frame.from_local(xy), xy)
    d = frame.as_dict()
    assert d["crs"] is None and d["north"] == "true"
    assert d["origin_lat_deg"] == pytest.approx(55.72, abs=0.01) and d["origin_lon_deg"] == pytest.approx(
        37.62, abs=0.01
    )
    assert f"{d['origin_lat_deg']:.7f}" in frame.describe()


def test_a_crs_however_spelled_is_named_by_its_authority():
    city = load_city(DATA / "city3d" / "delft_bgt_buildings.geojson")
    frame = MapFrame.of(city)
    assert frame.as_dict() == {"crs": "EPSG:28992", "north": "grid"}
    rd = np.array([[85030.0, 447500.0], [84990.5, 447610.25]])
    assert np.abs(frame.from_local(frame.to_local(rd)) - rd).max() < 1e-3


def test_land_check_round_trips_a_known_pose_through_rd(tmp_path, capsys):
    """A real AHN3 patch in EPSG:28992, turned and shifted into a vehicle frame by a known
    similarity; zones and prior given in EPSG:28992. The printed x, y, yaw and scale put
    the patch back where it was in EPSG:28992, and carry each zone's corners in the cloud
    back onto the corners given."""
    from perception.cloud import PointCloud, read_cloud, write_cloud
    from tests.perception.test_delft import land_check_on_bgt

    rd = read_cloud(DATA / "lidar" / "delft_ahn3_cropped_2.laz").xyz
    centre = np.array([85030.0, 447500.0])  # over the long 13 m roof and its row of houses
    patch = rd[np.hypot(*(rd[:, :2] - centre).T) < 25]
    yaw_true, origin = 212.0, np.array([-40.0, 17.0])
    cloud = patch.copy()
    cloud[:, :2] = rotate_deg(patch[:, :2] - centre, -yaw_true) + origin
    path = write_cloud(tmp_path / "patch.ply", PointCloud(cloud))
    params = tmp_path / "bgt.toml"
    params.write_text("[filters]\naltitude_min_m = 2.0\n[contour]\nmap_overhang_m = 0.27\n")
    zone = centre + np.array([[-2, -2], [2, -2], [2, 2], [-2, 2]])
    code = land_check_on_bgt(
        path,
        ";".join(f"{x},{y}" for x, y in zone),
        f"{centre[0] + 6},{centre[1] - 5}",
        *("--params", str(params), "--json", "--png", str(tmp_path / "check.png")),
    )
    out = json.loads(capsys.readouterr().out)
    assert code in (0, 3) and out["frame"] == {"crs": "EPSG:28992", "north": "grid"}
    m = out["match"]
    assert m["accepted"], m["reason"]

    def to_rd(xy):
        return m["scale"] * rotate_deg(np.asarray(xy, float), m["yaw_deg"]) + [m["x_m"], m["y_m"]]

    assert np.hypot(*(to_rd(origin)[0] - centre)) < 0.5
    assert abs(wrap_deg(m["yaw_deg"] - yaw_true)) < 1.0
    assert np.abs(to_rd(out["zones"][0]["corners_cloud"]) - zone).max() < 0.01
    # the picture draws the map's footprints over the scan (red for an accepted match):
    # drawn through the local frame's match, they are there
    import matplotlib.pyplot as plt

    rgb = plt.imread(tmp_path / "check.png")[..., :3]
    red = (rgb[..., 0] > 0.9) & (rgb[..., 1] < 0.2) & (rgb[..., 2] < 0.2)
    assert red.sum() > 500, red.sum()


def test_a_match_without_a_pose_is_not_carried_anywhere():
    from perception.match_result import rejected

    def never(_xy):
        raise AssertionError("a match without a pose has nothing to carry")

    m = rejected("too little outline to match")
    assert not m.posed and m.expressed(never, np.zeros((3, 2))) is m
    assert MatchResult(1.0, 2.0, 3.0, 0.9, 0.5, True, 1.0, 1.0).posed


@pytest.mark.parametrize(
    ("option", "value"),
    [("--prior", "4.365,52.015"), ("--zone", "4.36,52.01;4.37,52.01;4.37,52.02;4.36,52.02")],
)
def test_a_position_typed_in_another_frame_is_refused_naming_the_frame(tmp_path, capsys, option, value):
    """Degrees given for an EPSG:28992 map land 455 km away: refused before any work."""
    from perception.cloud import PointCloud, write_cloud
    from tests.perception.test_delft import land_check_on_bgt

    path = write_cloud(tmp_path / "c.ply", PointCloud(np.random.default_rng(0).uniform(0, 10, (500, 3))))
    zone, prior = "85028,447498;85032,447498;85032,447502;85028,447502", "85030,447500"
    args = (value, prior) if option == "--zone" else (zone, value)
    assert land_check_on_bgt(path, *args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert (
        len(err) == 1 and f"{option} {value} (in EPSG:28992) lies 45" in err[0] and "km off the map" in err[0]
    )
