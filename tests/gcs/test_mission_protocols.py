"""The gimbal and camera protocols a coverage mission is built with follow the firmware:
the newest each release takes, so a 4.0.7 upload is not refused item by item."""

from types import SimpleNamespace

import numpy as np

from gcs.firmware_support import mission_protocols
from gcs.tui.plan_pane import coverage_status


def test_each_release_gets_the_newest_protocols_it_takes():
    assert mission_protocols("ardupilot", (4, 0, 7), plane=True) == ("roi", "v1")  # ArduPlane 4.0
    assert mission_protocols("ardupilot", (4, 0, 7), plane=False) == ("v1", "v1")
    assert mission_protocols("ardupilot", (4, 3, 0), plane=True) == ("v2", "v1")
    assert mission_protocols("ardupilot", (4, 5, 7), plane=True) == ("v2", "v2")
    assert mission_protocols("px4", (1, 14, 0), plane=True) == ("v2", "v2")
    assert mission_protocols("ardupilot", None, plane=True) == ("v2", "v2")


def _plan(points: int, uavs: int, notes: dict):
    reach = np.zeros(100, bool)
    reach[:points] = True
    return SimpleNamespace(
        reachable=reach, coverage_fraction=1.0, uavs=[object()] * uavs, notes=notes, timing_s={"total": 1.0}
    )


def test_a_plan_that_flies_fewer_uavs_than_asked_says_so_and_a_sparse_view_is_named():
    protocols = ("v1", "v1", "for vehicle 1's ardupilot 4.0.7")
    text = coverage_status(_plan(1, 1, {"uavs": "1 vantage points for 2 UAVs: 1 fly"}), 2, protocols)
    assert "of 1 surface point " in text and "zoom out" in text
    assert "1 of 2 UAVs fly" in text and "1 vantage points for 2 UAVs" in text
    assert "gimbal v1, camera v1 (for vehicle 1's ardupilot 4.0.7)" in text
    text = coverage_status(_plan(80, 2, {}), 2, protocols)
    assert "of 80 surface points" in text and "zoom out" not in text and "; 2 UAVs" in text
