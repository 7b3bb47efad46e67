"""`vantage map info` and `vantage plan perch` as a user runs them."""

import json
import subprocess
import sys

import pytest

from gcs.cli import main
from gcs.defaults import DEFAULT_POI_LAT_LON_ALT
from tests.conftest import DATA

SINGAPORE = str(DATA / "osm" / "singapore_cbd_buildings.geojson")
POI = ",".join(str(v) for v in DEFAULT_POI_LAT_LON_ALT)


def test_map_info_json(capsys):
    assert main(["map", "info", str(DATA / "osm" / "moscow_danilovsky.osm"), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["solids"] == 577 and info["heights"]["default"] == 155
    assert 55.7 < info["bbox_lat_lon"]["south"] < info["bbox_lat_lon"]["north"] < 55.74


def test_plan_perch_json_png_and_file(tmp_path, capsys):
    png, out = tmp_path / "p.png", tmp_path / "plan.json"
    code = main(
        ["plan", "perch", "--map", SINGAPORE, "--poi", POI, "--json", "--png", str(png), "-o", str(out)]
    )
    assert code == 0
    result = json.loads(capsys.readouterr().out)
    assert len(result["perches"]) == 3 and result["feasible_edges"]
    best = result["perches"][0]
    assert {"position_local_m", "lat", "lon", "alt_m", "distance_m", "building_id"} <= set(best)
    assert best["distance_m"] <= 50.0
    assert abs(best["lat"] - DEFAULT_POI_LAT_LON_ALT[0]) < 0.001
    assert "total" in result["timing_s"] and result["frame"]["origin_lat_deg"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    assert json.loads(out.read_text())["perches"] == result["perches"]


def test_plan_perch_foi_local(capsys):
    code = main(
        [
            "plan",
            "perch",
            "--map",
            SINGAPORE,
            "--json",
            "--foi-local",
            "-306,-266,0;-301,-266,0;-301,-261,0;-306,-261,0",
        ]
    )
    assert code == 0
    result = json.loads(capsys.readouterr().out)
    assert result["target_kind"] == "h-foi" and result["feasible_points"]


@pytest.mark.parametrize(
    ("argv", "code", "message"),
    [
        (["plan", "perch", "--map", SINGAPORE, "--poi", "1.0,1.0,0"], 2, "outside the map"),
        (["plan", "perch", "--map", SINGAPORE, "--poi", "1.28,103.85"], 2, "--poi expects 3"),
        (["plan", "perch", "--map", "/nonexistent.osm", "--poi-local", "0,0,0"], 2, "map file not found"),
        (["plan", "perch", "--map", SINGAPORE, "--poi-local", "-305.6,-264.6,400"], 3, "no feasible perch"),
        (["plan", "perch", "--map", SINGAPORE, "--foi-local", "0,0,0;1,0,0"], 2, "expects 4 points"),
    ],
)
def test_errors_are_one_line_and_exit_nonzero(capsys, argv, code, message):
    assert main(argv) == code
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_console_entry_point_runs_as_a_process():
    proc = subprocess.run(
        [sys.executable, "-m", "gcs.cli", "--help"], capture_output=True, text=True, timeout=60, check=False
    )
    assert proc.returncode == 0 and "plan" in proc.stdout and "map" in proc.stdout
