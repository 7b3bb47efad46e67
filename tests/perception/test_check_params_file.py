"""The landing check's parameter tables: every one reachable, written and read back alike."""

from __future__ import annotations

import dataclasses
import tomllib

import pytest

from gcs.cli import main
from missions.procedures.procedure_file import load_procedure
from perception.params_file import CHECK_TABLES, load_check_params, unit_of
from perception.pipeline import LandingCheckParams
from planning.errors import InputError
from tests.conftest import DATA


def test_print_params_writes_every_table_and_key_and_reads_back(tmp_path, capsys):
    assert main(["land-check", "--print-params"]) == 0
    text = capsys.readouterr().out
    data = tomllib.loads(text)
    assert list(data) == ["filters", "contour", "match", "zone"]
    for table, cls in CHECK_TABLES.items():
        assert set(data[table]) == {f.name for f in dataclasses.fields(cls)}, table
    assert data["contour"]["map_overhang_m"] == 0.0
    assert "alpha_m = 2.0  # m, within 0.1..50" in text
    assert "roughness_max_mm = 20.0  # mm, within 0..1000" in text
    path = tmp_path / "defaults.toml"
    path.write_text(text)
    assert load_check_params(path) == LandingCheckParams()


def test_a_file_sets_any_stage_and_print_params_shows_it(tmp_path, capsys):
    path = tmp_path / "bgt.toml"
    path.write_text(
        "[filters]\naltitude_min_m = 2.0\n[contour]\nmap_overhang_m = 0.27\n"
        "[match]\nsupport_min_m = 3.0\n[zone]\nroughness_max_mm = 15.0\n"
    )
    p = load_check_params(path, search_radius_m=7.0)
    assert (
        p.filters.altitude_min_m,
        p.contour.map_overhang_m,
        p.match.support_min_m,
        p.zone.roughness_max_mm,
    ) == (
        2.0,
        0.27,
        3.0,
        15.0,
    )
    assert p.search_radius_m == 7.0
    assert main(["land-check", "--print-params", "--params", str(path)]) == 0
    data = tomllib.loads(capsys.readouterr().out)
    assert data["contour"]["map_overhang_m"] == 0.27 and data["zone"]["roughness_max_mm"] == 15.0


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[filter]\nvoxel_m = 0.2\n", r"unknown table or key \[filter\]"),
        ("[match]\nsupport_min = 3\n", r"\[match\]: unknown parameter 'support_min'"),
        ("[contour]\nmap_overhang_m = 9.0\n", r"\[contour\]: map_overhang_m must be within 0..5"),
        ("[zone]\nmin_points = 'many'\n", r"\[zone\]: min_points: expected an integer"),
        ("[zone]\n[landing]\n", r"\[landing\] is the former name of \[zone\]"),
        ("contour = 3\n", r"\[contour\] must be a table"),
    ],
)
def test_a_bad_parameter_file_is_one_line_naming_it(tmp_path, capsys, text, message):
    import re

    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError, match=message):
        load_check_params(path)
    assert main(["land-check", "--print-params", "--params", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.search(message, err[0]), err


def test_procedure_files_read_the_same_tables_and_the_former_name(tmp_path):
    source = (DATA / "procedures" / "parliament_house.toml").read_text()
    assert "[zone]" in source
    spec = load_procedure(DATA / "procedures" / "parliament_house.toml")
    assert spec.check.match.scale_uncertainty == 0.02 and spec.check.zone.roughness_max_mm == 20.0
    old = tmp_path / "old.toml"
    old.write_text(
        source.replace("../osm/", str(DATA / "osm") + "/")
        .replace("[zone]", "[landing]")
        .replace("roughness_max_mm = 20.0", "roughness_max_mm = 12.0")
    )
    assert load_procedure(old).check.zone.roughness_max_mm == 12.0


def test_units_come_from_the_names():
    assert [unit_of(n) for n in ("alpha_m", "roughness_max_mm", "slope_max_deg", "planarity_max")] == [
        "m",
        "mm",
        "deg",
        "",
    ]


def test_land_check_without_its_inputs_says_what_is_missing(capsys):
    assert main(["land-check", "scan.ply"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "vantage: error: land-check needs --map, --zone, --prior (or --print-params)"
