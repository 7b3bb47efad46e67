import pytest

from planning.errors import InputError
from planning.params import load_params
from planning.perch import PerchParams


def test_thesis_defaults():
    p = PerchParams()
    assert (p.camera_range_m, p.safety_distance_m, p.camera_height_m, p.edge_step_m) == (50, 1, 0.5, 1)
    assert p.roof_area_min_m2 == 9.0


def test_toml_overrides_and_errors(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("[perch]\ncamera_range_m = 80\nedge_step_m = 0.1\n")
    p = load_params(PerchParams, path, table="perch")
    assert (p.camera_range_m, p.edge_step_m, p.safety_distance_m) == (80.0, 0.1, 1.0)
    path.write_text("[perch]\ncamera_rnage_m = 80\n")
    with pytest.raises(InputError, match="unknown parameter 'camera_rnage_m'"):
        load_params(PerchParams, path, table="perch")
    path.write_text('[perch]\ncamera_range_m = "far"\n')
    with pytest.raises(InputError, match="camera_range_m: expected a number"):
        load_params(PerchParams, path, table="perch")
    path.write_text("[perch]\ncamera_range_m = -1\n")
    with pytest.raises(InputError, match=r"\[perch\]: camera_range_m must be within 0.1..10000, got -1"):
        load_params(PerchParams, path, table="perch")
    path.write_text("[perch\n")
    with pytest.raises(InputError, match="not valid TOML"):
        load_params(PerchParams, path, table="perch")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[perhc]\ncamera_range_m = 80\n", r"unknown table or key \[perhc\]; this command reads \[perch\]"),
        ("[perch]\ncamera_range_m = 80\n[match]\nx = 1\n", r"unknown table or key \[match\]"),
        ("[perch]\ncamera_range_m = nan\n", "expected a finite number"),
        ("[perch]\ncamera_range_m = inf\n", "expected a finite number"),
    ],
)
def test_a_table_or_number_the_command_cannot_use_is_named(tmp_path, text, message):
    path = tmp_path / "p.toml"
    path.write_text(text)
    with pytest.raises(InputError, match=message):
        load_params(PerchParams, path, table="perch")


def test_binary_garbage_is_not_a_traceback(tmp_path):
    path = tmp_path / "p.toml"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(InputError, match="not a text file"):
        load_params(PerchParams, path, table="perch")


PARAMETER_CLASSES = [
    "perception.params.FilterParams",
    "perception.params.ContourParams",
    "perception.landing.LandingParams",
    "perception.matching.MatchParams",
    "perception.matching_thesis.ThesisMatchParams",
    "perception.pipeline.LandingCheckParams",
    "planning.perch.params.PerchParams",
    "planning.coverage.params.CameraParams",
    "planning.coverage.params.PsoParams",
    "planning.coverage.params.UavParams",
    "planning.coverage.params.GaParams",
    "planning.coverage.params.CoverageParams",
    "missions.procedures.params.ProcedureParams",
]


def _class(dotted: str):
    import importlib

    module, name = dotted.rsplit(".", 1)
    return getattr(importlib.import_module(module), name)


@pytest.mark.parametrize("dotted", PARAMETER_CLASSES)
def test_every_number_a_file_can_set_has_a_range_its_default_keeps(dotted):
    """A numeric parameter without a declared range would take -1 or 1e9 from a file."""
    import dataclasses
    import typing

    from planning.param_bounds import bounds_of

    cls = _class(dotted)
    hints, bounds = typing.get_type_hints(cls), bounds_of(cls)
    numeric = {
        f.name
        for f in dataclasses.fields(cls)
        if {float, int} & {hints[f.name], *typing.get_args(hints[f.name])} and hints[f.name] is not bool
    }
    assert numeric - set(bounds) == set()
    cls()  # the defaults are inside their own ranges


@pytest.mark.parametrize(
    ("table", "text", "message"),
    [
        ("filters", "voxel_m = -1", r"\[filters\]: voxel_m must be within 0.001..2, got -1.0"),
        ("filters", "altitude_min_m = 30", "altitude_min_m 30.0 must be below altitude_max_m 20.0"),
        ("procedure", "zone_tolerance_m = 1e9", "zone_tolerance_m must be within 0..50"),
        (
            "procedure",
            "recheck_heights_m = [9, -4]",
            r"recheck_heights_m must be within 0..28, got \(9.0, -4.0\)",
        ),
        ("procedure", "recheck_heights_m = 9", "recheck_heights_m: expected a list"),
        ("perch", "top_k = 0", "top_k must be within 1..1000, got 0"),
    ],
)
def test_out_of_range_numbers_are_named_with_their_file_table_and_key(tmp_path, table, text, message):
    from missions.procedures.params import ProcedureParams
    from perception.params import FilterParams

    cls = {"filters": FilterParams, "procedure": ProcedureParams, "perch": PerchParams}[table]
    path = tmp_path / "p.toml"
    path.write_text(f"[{table}]\n{text}\n")
    with pytest.raises(InputError, match=message) as info:
        load_params(cls, path, table=table)
    assert str(info.value).startswith(f"{path} [{table}]")
