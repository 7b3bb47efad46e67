"""Mission files round-trip, and independent readers agree: MAVSDK (.plan), pymavlink (.waypoints)."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from missions.formats import read_mission_file, write_mission_file
from missions.items import (
    Mission,
    do_jump,
    do_set_roi_location,
    fence_circle,
    fence_polygon_vertex,
    gimbal_pitch_yaw,
    image_start_capture,
    land,
    loiter_time,
    rally_point,
    return_to_launch,
    takeoff,
    waypoint,
)
from planning.errors import InputError

HOME = (1.2841, 103.8515, 12.0)


def sample_mission() -> Mission:
    return Mission(
        (
            takeoff(1.2841, 103.8515, 20.0),
            waypoint(1.2845, 103.8520, 30.5, hold_s=2.0),
            do_set_roi_location(1.2850, 103.8525, 5.0),
            gimbal_pitch_yaw(-45.0, 10.0),
            image_start_capture(0.0, 1, 0),
            loiter_time(1.2846, 103.8522, 30.0, 20.0),
            do_jump(1, 3),
            land(1.2841, 103.8515, 0.0),
        ),
        home=HOME,
    )


def sample_fence() -> Mission:
    sq = [(1.283, 103.850), (1.286, 103.850), (1.286, 103.853), (1.283, 103.853)]
    return Mission(
        tuple([fence_polygon_vertex(a, b, 4) for a, b in sq] + [fence_circle(1.2845, 103.852, 30.0, False)]),
        1,
    )


def _same(a: Mission, b: Mission) -> None:
    assert len(a) == len(b)
    for x, y in zip(a.items, b.items, strict=True):
        assert (x.command, x.frame, x.x, x.y, x.autocontinue) == (
            y.command,
            y.frame,
            y.x,
            y.y,
            y.autocontinue,
        )
        for u, v in zip((*x.params(), x.z), (*y.params(), y.z), strict=True):
            assert (math.isnan(u) and math.isnan(v)) or u == pytest.approx(v, abs=1e-6)


def test_plan_round_trip(tmp_path):
    path = tmp_path / "m.plan"
    missions = {
        "mission": sample_mission(),
        "fence": sample_fence(),
        "rally": Mission((rally_point(1.285, 103.851, 40.0),), 2),
    }
    write_mission_file(path, missions, firmware="ardupilot", vehicle="copter")
    doc = json.loads(path.read_text())
    assert doc["mission"]["firmwareType"] == 3 and doc["mission"]["plannedHomePosition"] == list(HOME)
    assert doc["mission"]["items"][6]["params"][0] == 2  # DO_JUMP names the target's doJumpId
    back = read_mission_file(path)
    for kind in ("mission", "fence", "rally"):
        _same(missions[kind], back[kind])
    assert back["mission"].home == HOME


def test_waypoints_round_trip(tmp_path):
    path = tmp_path / "m.waypoints"
    write_mission_file(path, {"mission": sample_mission()})
    lines = path.read_text().splitlines()
    assert lines[0] == "QGC WPL 110" and lines[1].split("\t")[3] == "16"  # home first
    _same(sample_mission(), read_mission_file(path)["mission"])


@given(
    st.lists(
        st.tuples(st.floats(-89, 89), st.floats(-179, 179), st.floats(-100, 5000)), min_size=1, max_size=30
    )
)
def test_waypoints_round_trip_property(tmp_path_factory, points):
    path = tmp_path_factory.mktemp("wp") / "p.waypoints"
    m = Mission(tuple(waypoint(a, b, c) for a, b, c in points))
    write_mission_file(path, {"mission": m})
    back = read_mission_file(path)["mission"]
    assert [(i.x, i.y) for i in back.items] == [(i.x, i.y) for i in m.items]
    assert all(abs(p.z - q.z) < 1e-6 for p, q in zip(back.items, m.items, strict=True))


def test_pymavlink_reads_our_waypoints_and_we_read_its(tmp_path):
    from pymavlink import mavwp

    path = tmp_path / "m.waypoints"
    mission = sample_mission()
    write_mission_file(path, {"mission": mission})
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) == len(mission) + 1  # + home
    for seq, item in enumerate(mission.items, start=1):
        wp = loader.wp(seq)
        assert wp.command == item.command and wp.frame == item.frame
        assert round(wp.x * 1e7) == item.x and round(wp.y * 1e7) == item.y
        assert wp.z == pytest.approx(item.z)
    assert loader.wp(7).param1 == 2  # WPL DO_JUMP names the line (1-based with home)
    # the reverse direction: a file pymavlink writes
    out = tmp_path / "theirs.waypoints"
    loader.save(str(out))
    _same(mission, read_mission_file(out)["mission"])


@pytest.fixture
def mavsdk_gcs():
    from tests.mavsdk_peers import MavsdkGcs, MavsdkVehicle

    vehicle = MavsdkVehicle()
    gcs = MavsdkGcs(f"udpout://127.0.0.1:{vehicle.port}")
    yield gcs
    gcs.close()
    vehicle.close()


def test_mavsdk_imports_our_plan(tmp_path, mavsdk_gcs):
    path = tmp_path / "m.plan"
    missions = {
        "mission": sample_mission(),
        "fence": sample_fence(),
        "rally": Mission((rally_point(1.285, 103.851, 40.0),), 2),
    }
    write_mission_file(path, missions)
    imported = mavsdk_gcs.mission_raw.import_qgroundcontrol_mission(str(path))
    ours = missions["mission"].items
    theirs = imported.mission_items
    assert len(theirs) == len(ours)
    for seq, (a, b) in enumerate(zip(ours, theirs, strict=True)):
        assert (b.seq, b.command, b.frame, b.x, b.y) == (seq, a.command, a.frame, a.x, a.y)
        assert b.z == pytest.approx(a.z)
        expected = list(a.params())
        if a.command == 177:  # DO_JUMP: MAVSDK keeps the file's doJumpId (our 0-based seq + 1)
            expected[0] += 1
        for u, v in zip(expected, (b.param1, b.param2, b.param3, b.param4), strict=True):
            assert (math.isnan(u) and math.isnan(v)) or v == pytest.approx(u)
    assert len(imported.geofence_items) == len(missions["fence"]) and len(imported.rally_items) == 1


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{", "not valid JSON"),
        ('{"fileType": "Other"}', "not a QGroundControl plan"),
        ('{"fileType": "Plan", "mission": {"items": [{"type": "ComplexItem"}]}}', "complex item"),
        (
            '{"fileType": "Plan", "mission": {"items": [{"type": "SimpleItem", "command": 16, "frame": 3, '
            '"params": [0, 0, 0, 0, 95, 0, 10]}]}}',
            r"latitude/longitude \(95",
        ),
        (
            '{"fileType": "Plan", "mission": {"items": [{"type": "SimpleItem", "command": 16, "frame": 3, '
            '"params": [0, 0, 0, null, null, null, 10]}]}}',
            r"mission item 0 \(NAV_WAYPOINT\): latitude/longitude missing",
        ),
        (
            '{"fileType": "Plan", "mission": {"items": [{"type": "SimpleItem", "command": 16, "frame": 3, '
            '"params": [0, 0, 0, 0, NaN, 103.8, 10]}]}}',
            "latitude/longitude missing",
        ),
    ],
)
def test_bad_plan_files(tmp_path, content, message):
    path = tmp_path / "bad.plan"
    path.write_text(content)
    with pytest.raises(InputError, match=message):
        read_mission_file(path)


def test_a_takeoff_without_a_position_means_here(tmp_path):
    path = tmp_path / "t.plan"
    path.write_text(
        '{"fileType": "Plan", "mission": {"items": [{"type": "SimpleItem", "command": 22, "frame": 3, '
        '"params": [0, 0, 0, null, null, null, 10]}]}}'
    )
    item = read_mission_file(path)["mission"].items[0]
    assert (item.x, item.y, item.z) == (0, 0, 10.0)


@pytest.mark.parametrize(
    ("row", "message"),
    [
        ("1\t0\t3\t16\t0\t0\t0\t0\tnan\t103.8\t10\t1", "latitude/longitude missing"),
        ("1\t0\t3\t16\t0\t0\t0\t0\tinf\t103.8\t10\t1", "must be finite"),
        ("1\t0\t3\t16\t0\t0\t0\t0\t1.2\t1e30\t10\t1", "outside"),
        # an altitude in centimetres where metres were meant: 3 km up is not a typo caught late
        ("1\t0\t3\t16\t0\t0\t0\t0\t1.2\t103.8\t30000\t1", r"altitude 30000 m outside -500..20000 m"),
    ],
)
def test_bad_waypoint_rows_name_the_line(tmp_path, row, message):
    path = tmp_path / "bad.waypoints"
    path.write_text("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t1.2\t103.8\t0\t1\n" + row + "\n")
    with pytest.raises(InputError, match=rf"line 3\b.*{message}"):
        read_mission_file(path)


def test_at_most_65535_items():
    item = waypoint(1.0, 2.0, 3.0)
    assert len(Mission((item,) * 65_535)) == 65_535
    with pytest.raises(InputError, match="at most 65535"):
        Mission((item,) * 65_536)


def test_item_validation():
    with pytest.raises(InputError, match="DO_JUMP to item 5"):
        Mission((waypoint(1, 2, 3), do_jump(5, 1)))
    with pytest.raises(InputError, match="not a fence command"):
        Mission((waypoint(1, 2, 3),), 1)
    with pytest.raises(InputError, match="polygon of 4 vertices"):
        Mission((fence_polygon_vertex(1, 2, 4), fence_polygon_vertex(1, 3, 4)), 1)
    with pytest.raises(InputError, match="longitude"):
        waypoint(1.0, 190.0, 3)
    assert return_to_launch().name == "NAV_RETURN_TO_LAUNCH"


def test_kml_and_geojson_export(tmp_path):
    import xml.etree.ElementTree as ET

    write_mission_file(tmp_path / "m.kml", {"mission": sample_mission()})
    root = ET.parse(tmp_path / "m.kml").getroot()
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    coords = root.find(".//k:LineString/k:coordinates", ns).text.split()
    assert len(coords) == 5  # takeoff, waypoint, ROI, loiter, land
    write_mission_file(tmp_path / "m.geojson", {"mission": sample_mission()})
    doc = json.loads((tmp_path / "m.geojson").read_text())
    assert doc["features"][0]["geometry"]["type"] == "LineString"
    assert doc["features"][1]["geometry"]["coordinates"][:2] == [103.8515, 1.2841]


def test_planned_home_falls_back_to_the_first_positioned_item():
    m = Mission((return_to_launch(), waypoint(1.5, 103.5, 40.0)))
    assert m.planned_home == (1.5, 103.5, 0.0)
    assert sample_mission().planned_home == HOME
    assert Mission(()).planned_home == (0.0, 0.0, 0.0)
