"""``vantage plan coverage`` end to end: JSON, picture, and fixed-wing missions with fences."""

from __future__ import annotations

import json

import pytest

from gcs.cli import main
from missions.formats.files import read_mission_file
from missions.mavlink_enums import mavlink
from tests.conftest import DATA


def test_plan_coverage_writes_json_picture_and_missions(tmp_path, capsys):
    png, out = tmp_path / "c.png", tmp_path / "plan.json"
    code = main(
        [
            "plan",
            "coverage",
            "--scenario",
            str(DATA / "scenarios" / "thesis_4m_hazard.toml"),
            "--json",
            "--png",
            str(png),
            "-o",
            str(out),
            "--missions",
            str(tmp_path / "missions"),
        ]
    )
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["coverage_fraction"] == 1.0 and d["unreachable_points"] == 0
    assert {"surface_points_m", "uavs", "exposure", "timing_s"} <= set(d)
    assert len(d["surface_points_m"]) == 4 and d["uavs"][0]["length_m"] > 0
    assert png.stat().st_size > 20_000 and json.loads(out.read_text())["uavs"]
    files = read_mission_file(tmp_path / "missions" / "uav1.plan")
    cmds = [i.command for i in files["mission"].items]
    assert cmds[0] == mavlink.MAV_CMD_NAV_TAKEOFF and cmds[-1] == mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH
    assert cmds[-2] == mavlink.MAV_CMD_DO_JUMP
    assert mavlink.MAV_CMD_IMAGE_START_CAPTURE in cmds and mavlink.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW in cmds
    fence = [i.command for i in files["fence"].items]
    assert fence.count(mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION) == 1  # the hazard's keep-out circle
    assert mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION in fence


def test_waypoints_missions_keep_their_fence_beside_them(tmp_path, capsys):
    folder = tmp_path / "wpl"
    scenario = str(DATA / "scenarios" / "thesis_4m_hazard.toml")
    argv = [
        "plan",
        "coverage",
        "--scenario",
        scenario,
        "--missions",
        str(folder),
        "--mission-format",
        "waypoints",
    ]
    assert main([*argv, "--gimbal", "roi", "--camera", "v1"]) == 0
    assert "holds no geofence" in capsys.readouterr().err
    kinds = {i.name for i in read_mission_file(folder / "uav1.waypoints")["mission"].items}
    assert {"DO_SET_ROI", "DO_DIGICAM_CONTROL"} <= kinds and "IMAGE_START_CAPTURE" not in kinds
    fence = read_mission_file(folder / "uav1_fence.plan")["fence"]
    assert any(i.command == mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION for i in fence.items)


def test_plan_coverage_refuses_a_map_without_an_area(capsys):
    code = main(["plan", "coverage", "--map", str(DATA / "osm" / "moscow_danilovsky.osm")])
    assert code == 2 and "--area" in capsys.readouterr().err


def test_plan_coverage_reads_parameter_tables_and_names_a_bad_key(tmp_path, capsys):
    params = tmp_path / "p.toml"
    small = [
        "plan",
        "coverage",
        "--scenario",
        str(DATA / "scenarios" / "thesis_4m.toml"),
        "--params",
        str(params),
    ]
    params.write_text("[uav]\nturn_radius_min_m = 25.0\n[coverage]\nseed = 3\n")
    code = main([*small, "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0
    assert all(u["limits"]["turn_radius_min_m"] >= 25.0 for u in d["uavs"])
    params.write_text("[uav]\nturn_radius_m = 25.0\n")
    assert main(small) == 2 and "turn_radius_m" in capsys.readouterr().err


def test_plan_coverage_names_a_bad_table_or_value(tmp_path, capsys):
    params = tmp_path / "p.toml"
    small = [
        "plan",
        "coverage",
        "--scenario",
        str(DATA / "scenarios" / "thesis_4m.toml"),
        "--params",
        str(params),
    ]
    for text, named in (
        ("[camra]\naov_deg = 40\n", "camra"),
        ('[coverage]\nhazard_fitness = "worst"\n', "worst"),
        ("[coverage]\nuav = 3\n", "uav"),
        ('[pso]\nparticles = "many"\n', "particles"),
        ("[pso]\nparticles = 0\n", "[pso]: particles must be within 1..10000, got 0"),
        ("[ga]\npopulation = 0\n", "[ga]: population must be within 2..100000, got 0"),
        (
            "[camera]\nrange_min_m = 300\nrange_max_m = 10\n",
            "range_min_m 300.0 must be below range_max_m 10.0",
        ),
        ("[coverage]\nhazard_keep_out_m = -5\n", "hazard_keep_out_m must be within 0..5000"),
    ):
        params.write_text(text)
        assert main(small) == 2 and named in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text(
        '[[city.building]]\nshape = "prism"\ncenter_m = [0, 0]\nsize_m = [3]\nsides = "six"\n'
        "height_m = 5\n[area]\nbounds_m = [0, 0, 4, 4]\n"
    )
    assert main(["plan", "coverage", "--scenario", str(bad)]) == 2 and "sides" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--scenario", str(DATA / "scenarios" / "thesis_20m.toml")], "not both"),
        (["--area", "40.0,-74.0;40.001,-74.0;40.001,-74.001"], "km from the map's buildings"),
        # a whole region at the finest interval: refused before a 550 GiB grid is asked for
        (
            ["--area", "1.20,103.70;1.40,103.70;1.40,104.0;1.20,104.0", "--interval-m", "0.1"],
            "ground samples; at most 4,000,000",
        ),
    ],
)
def test_a_map_and_an_area_that_cannot_go_together_are_refused(capsys, extra, message):
    argv = ["plan", "coverage", "--map", str(DATA / "osm" / "singapore_cbd_buildings.geojson")]
    if "--scenario" in extra:
        argv += ["--area", "1.28,103.85;1.281,103.85;1.281,103.851"]
    assert main([*argv, *extra]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("interval", ["0", "-1", "nan", "inf", "1e9"])
def test_a_sampling_interval_out_of_range_is_one_line(capsys, interval):
    argv = ["plan", "coverage", "--map", str(DATA / "osm" / "singapore_cbd_buildings.geojson")]
    argv += ["--area", "1.28,103.85;1.281,103.85;1.281,103.851", "--interval-m", interval]
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "--interval-m" in err and "Traceback" not in err


def test_a_plan_whose_skies_do_not_fit_in_one_process_is_refused_in_a_line(capsys, monkeypatch):
    # the 20 m scenario's 1,876 points hold 27.9 MB of skies: on a machine of 40 MB, too many
    monkeypatch.setattr("planning.coverage.sky_memory.physical_memory_bytes", lambda: 40 * 10**6)
    code = main(["plan", "coverage", "--scenario", str(DATA / "scenarios" / "thesis_20m.toml")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and not any("Traceback" in line for line in err)
    assert err[-1].startswith("vantage: error: 1,876 surface points need 0.0279 GB of skies at 3 deg")
    assert "plan in tiles (--workers N)" in err[-1]
