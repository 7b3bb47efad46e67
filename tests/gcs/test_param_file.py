"""Parameter files in the three formats ground stations write, and their bad lines."""

from __future__ import annotations

import pytest

from gcs.mavlink import mavlink
from gcs.param_file import KEPT_BY_THE_VEHICLE, format_value, read_param_file, same_value, write_param_file
from gcs.params import ParamValue
from planning.errors import InputError


def test_mavproxy_mission_planner_and_qgc_files_read_alike(tmp_path):
    mavproxy = tmp_path / "a.parm"
    mavproxy.write_text("# saved by MAVProxy\nRTL_ALT 3000\nWPNAV_SPEED   500.5  # cm/s\n")
    planner = tmp_path / "b.param"
    planner.write_text("RTL_ALT,3000\r\nWPNAV_SPEED,500.5\r\n")
    qgc = tmp_path / "c.params"
    qgc.write_text("# Onboard parameters\n1\t1\tRTL_ALT\t3000\t6\n1\t1\tWPNAV_SPEED\t500.5\t9\n")
    assert read_param_file(mavproxy) == read_param_file(planner) == read_param_file(qgc)
    assert read_param_file(qgc) == {"RTL_ALT": 3000.0, "WPNAV_SPEED": 500.5}


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("RTL_ALT\n", r":1: expected NAME VALUE"),
        ("RTL_ALT high\n", r"RTL_ALT = 'high' is not a number"),
        ("RTL_ALT nan\n", "not a finite number"),
        ("A_NAME_FAR_TOO_LONG_1 3\n", "is not a parameter name"),
        ("RTL_ALT 1\nrtl_alt 2\n", "RTL_ALT is given twice"),
        ("# nothing\n", "no parameters in the file"),
    ],
)
def test_bad_lines_are_named(tmp_path, text, message):
    path = tmp_path / "p.parm"
    path.write_text(text)
    with pytest.raises(InputError, match=message):
        read_param_file(path)


def test_values_are_written_as_the_vehicle_holds_them_and_read_back_the_same(tmp_path):
    real, integer = mavlink.MAV_PARAM_TYPE_REAL32, mavlink.MAV_PARAM_TYPE_INT16
    params = {
        "ATC_RAT_RLL_P": ParamValue("ATC_RAT_RLL_P", 0.13500000536441803, real, 0),  # float32 of 0.135
        "RTL_ALT": ParamValue("RTL_ALT", 3000.0, integer, 1),
    }
    path = write_param_file(tmp_path / "out.parm", params)
    assert path.read_text() == "ATC_RAT_RLL_P 0.135\nRTL_ALT 3000\n"
    back = read_param_file(path)
    assert all(same_value(back[n], p.value) for n, p in params.items())
    assert format_value(params["ATC_RAT_RLL_P"]) == "0.135"
    assert not same_value(0.135, 0.136)


def test_counters_and_totals_are_never_loaded_back():
    assert all(
        KEPT_BY_THE_VEHICLE.match(n) for n in ("STAT_RUNTIME", "STAT_BOOTCNT", "MIS_TOTAL", "FENCE_TOTAL")
    )
    assert not any(KEPT_BY_THE_VEHICLE.match(n) for n in ("RTL_ALT", "STAT", "FENCE_ACTION"))
