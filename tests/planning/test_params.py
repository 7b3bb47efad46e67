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
    with pytest.raises(InputError, match="must be > 0"):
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
