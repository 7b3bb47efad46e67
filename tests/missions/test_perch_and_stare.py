"""The perch-and-stare procedure against the simulator over lossy memory links: the happy
path to perching, a rejected match, an infeasible zone falling over to the next perch, a
verdict that flips on the re-check, link loss on the approach, and an abort at approval.
The simulated copter is GPS-denied: its own frame drifts from the map by metres and
degrees, and only the simulator's truth (which the GCS never reads) can say where it is."""

from __future__ import annotations

import threading
import time
from dataclasses import replace

import numpy as np
import pytest

from gcs import flight_modes
from gcs.mock_links import FaultModel
from gcs.sim.config import SimConfig
from gcs.sim.copter import CopterParams
from gcs.sim.estimate import DriftParams
from gcs.sim.in_process import start_simulated
from gcs.sim.lidar import box_mesh
from missions.procedures.procedure_file import load_procedure
from missions.procedures.state import Outcome
from tests.conftest import DATA
from tests.gcs.sim.conftest import wait_until

SPEC = load_procedure(DATA / "procedures" / "parliament_house.toml")
LOSSY = FaultModel(drop=0.03, delay_s=0.002, jitter_s=0.002, seed=9)


def flight(city, *, failsafe_s=None, seed=5, autopilot="ardupilot"):
    home = SPEC.home_map_m(city)
    config = SimConfig(
        speedup=30.0,
        gps_denied=True,
        drift=DriftParams(6.0, 8.0, seed=seed),
        home_map_m=(float(home[0]), float(home[1])),
        copter=CopterParams(max_climb_m_s=5.0, max_descent_m_s=3.0),
        gcs_failsafe_s=failsafe_s,
        autopilot=autopilot,
    )
    return start_simulated(city, config, LOSSY), home


def procedure(session, city, home, tmp_path, approve=lambda _r: True, check=None, params=None, **kw):
    return SPEC.build(
        session.vehicle,
        city,
        tmp_path,
        approve,
        home_map_m=home,
        check=check,
        params=params or replace(SPEC.procedure, max_perches=2),
        **kw,
    )


def states(result) -> list[str]:
    return [t.state for t in result.log]


def in_order(seq: list[str], wanted: list[str]) -> bool:
    it = iter(seq)
    return all(any(s == w for s in it) for w in wanted)


def held(sim) -> bool:
    return sim.mode.behaviour == flight_modes.HOLD and not sim.kin.on_ground


def zone_box(city, result_or_zone, height_m=1.0):
    zone = np.asarray(result_or_zone)
    c = zone.mean(axis=0)
    top = float(city.top_m[city.tree.query(__import__("shapely").Point(*c), predicate="intersects")].max())
    return box_mesh(c[0], c[1], top, 1.2, 0.8, height_m)


@pytest.mark.parametrize("autopilot", ["ardupilot", "px4"])
def test_happy_path_to_perching_within_30_cm_of_the_zone(singapore, tmp_path, autopilot):
    session, home = flight(singapore, autopilot=autopilot)
    with session as s:
        r = procedure(s, singapore, home, tmp_path).run()
        assert r.outcome == Outcome.PERCHING, r.reason
        wanted = ["planning", "origin", "uploading", "arming", "takeoff", "approach", "scanning", "checking",
                  "approval", "descending", "rechecking", "landing", "pointing", "perching"]  # fmt: skip
        assert in_order(states(r), wanted)
        truth = s.sim.true_position_m
        centre = np.asarray(r.zone_centre_map_m)
        assert np.hypot(*(truth[:2] - centre[:2])) < 0.3
        assert abs(truth[2] - centre[2]) < 0.05 and s.sim.kin.on_ground and not s.sim.armed
        drift = s.sim.estimate.drift
        assert np.hypot(drift.x_m - home[0], drift.y_m - home[1]) > 2 or abs(drift.yaw_deg) > 2
        # the GCS's own estimate of where it landed, through the match, agrees with the truth
        assert np.hypot(*(np.asarray(r.landed_map_m[:2]) - truth[:2])) < 0.3
        # the camera stares at the target: the ROI the vehicle resolved is on it
        target = np.asarray(SPEC.target(singapore).centre_m)
        assert np.hypot(*(s.sim.gimbal.roi_map_m[:2] - target[:2])) < 1.0
        assert len(r.checks) == 2 and r.state_s["checking"] > 0
        # the check was rehearsed on the ground, so the first one in flight started warm
        assert any("check rehearsed on the map" in t.reason for t in r.log), states(r)


def test_a_rejected_match_never_descends(singapore, tmp_path):
    strict = replace(SPEC.check, match=replace(SPEC.check.match, support_min_m=1e6))
    session, home = flight(singapore)
    with session as s:
        r = procedure(s, singapore, home, tmp_path, check=strict).run()
        assert r.outcome == Outcome.FAILED
        assert r.reason.count("match rejected") == 2  # both perches tried
        assert "descending" not in states(r) and "approval" not in states(r)
        # each perch was looked at twice: turned in the hover, scanned again, checked as one
        looked_twice = ["scanning", "turning", "second_look", "next_perch", "scanning", "turning"]
        assert in_order(states(r), looked_twice)
        assert len(r.checks) == 4
        first, second = r.checks[0], r.checks[1]
        assert not first["scan"]["merged_with_previous"] and second["scan"]["merged_with_previous"]
        assert second["counts"]["input"] > 1.5 * first["counts"]["input"]
        assert states(r)[-2] == "hold"
        wait_until(lambda: held(s.sim), 5, "the hold")
        assert s.sim.kin.position_m[2] > home[2] + 10  # it stayed up


def test_a_vehicle_that_does_not_turn_gets_one_look(singapore, tmp_path):
    strict = replace(SPEC.check, match=replace(SPEC.check.match, support_min_m=1e6))
    session, home = flight(singapore)
    with session as s:
        goto = s.vehicle.goto_local
        s.vehicle.goto_local = lambda n, e, d, yaw_deg=None: goto(n, e, d)  # the yaw is not flown
        params = replace(SPEC.procedure, max_perches=1, turn_timeout_s=2.0)
        r = procedure(s, singapore, home, tmp_path, check=strict, params=params).run()
        assert r.outcome == Outcome.FAILED and "match rejected" in r.reason
        assert any(t.state == "turning" and "no second look" in t.reason for t in r.log)
        assert "second_look" not in states(r) and len(r.checks) == 1
        assert "descending" not in states(r)


def test_an_infeasible_zone_falls_over_to_the_next_perch(singapore, tmp_path):
    session, home = flight(singapore)
    with session as s:
        proc = procedure(s, singapore, home, tmp_path)
        plan_zone = None

        def on_transition(t):  # a van parked on the first perch's zone before it is scanned
            nonlocal plan_zone
            if t.state == "uploading" and plan_zone is None:
                plan_zone = proc.result.zone_map
                s.sim.lidar.obstacles.append(zone_box(singapore, plan_zone))

        proc.journal.on_transition = on_transition
        r = proc.run()
        assert r.outcome == Outcome.PERCHING, r.reason
        assert r.perch_rank == 2
        first = r.checks[0]
        assert first["match"]["accepted"] and not first["land"] and "above the plane" in first["reason"]
        assert any(t.state == "next_perch" and "no feasible zone" in t.reason for t in r.log)
        assert in_order(states(r), ["scanning", "next_perch", "approach", "scanning", "approval", "perching"])
        centre = np.asarray(r.zone_centre_map_m)
        assert np.hypot(*(s.sim.true_position_m[:2] - centre[:2])) < 0.3


def test_a_verdict_that_flips_on_the_recheck_stops_the_descent(singapore, tmp_path):
    session, home = flight(singapore)
    with session as s:
        asked = []

        def approve(request):  # approve, and then something lands on the zone
            asked.append(request)
            if len(asked) == 1:
                corners = request.report.zones[0].corners_cloud
                local = np.column_stack([corners, np.zeros(4)])
                on_map = s.sim.estimate.map_from_local(local)[:, :2]
                s.sim.lidar.obstacles.append(zone_box(singapore, on_map))
            return True

        r = procedure(s, singapore, home, tmp_path, approve=approve).run()
        log = states(r)
        i = log.index("rechecking")
        assert log[i + 1 : i + 4] == ["checking", "hold", "next_perch"]
        assert "flipped" in r.log[i + 2].reason
        # it never went below the re-check height over the first zone
        assert r.outcome == Outcome.PERCHING and r.perch_rank == 2


def test_link_loss_on_the_approach_ends_in_the_vehicles_own_failsafe(singapore, tmp_path):
    session, home = flight(singapore, failsafe_s=1.5)
    with session as s:

        def cut_in_the_climb():
            # on the way up and over to the perch, by the simulator's own altitude: a
            # wall-clock delay after "takeoff" was not enough (a MISSION_START whose ACK was
            # lost is sent again a second later, 30 s of simulated flight, and the vehicle
            # had reached the scan point before the cut)
            deadline = time.monotonic() + 60
            while s.sim.kin.position_m[2] < home[2] + 3.0 and time.monotonic() < deadline:
                time.sleep(0.005)
            s.link.conn.set_faults(FaultModel(drop=1.0))
            s.sim.conn.set_faults(FaultModel(drop=1.0))

        watcher = threading.Thread(target=cut_in_the_climb, daemon=True)
        watcher.start()
        r = procedure(s, singapore, home, tmp_path).run()
        watcher.join(5)
        assert r.outcome == Outcome.LINK_LOST, r.reason
        # read before take-off and named: FS_GCS_ENABLE 1, RTL (ArduCopter's meaning)
        assert r.link_loss == "RTL after 1.5 s without GCS heartbeats (FS_GCS_ENABLE 1)"
        assert r.link_loss in r.reason
        assert "scanning" not in states(r) and "descending" not in states(r)
        wait_until(lambda: s.sim.mode.behaviour == flight_modes.RTL, 5, "the vehicle's own failsafe RTL")


def test_a_vehicle_far_from_its_home_is_refused_before_arming(singapore, tmp_path):
    home = SPEC.home_map_m(singapore)
    away = home[:2] + np.array([300.0, 0.0])
    config = SimConfig(speedup=30.0, home_map_m=(float(away[0]), float(away[1])))  # GPS: it knows
    with start_simulated(singapore, config) as s:
        r = procedure(s, singapore, home, tmp_path).run()
        assert r.outcome == Outcome.FAILED and "m from the procedure's home" in r.reason, r.reason
        assert "uploading" not in states(r) and "arming" not in states(r)
        assert not s.sim.armed and s.sim.missions.missions[0] == []


def test_a_plane_is_refused_before_anything_is_sent(singapore, tmp_path):
    home = SPEC.home_map_m(singapore)
    config = SimConfig(vehicle="plane", speedup=30.0, home_map_m=(float(home[0]), float(home[1])))
    with start_simulated(singapore, config) as s:
        r = procedure(s, singapore, home, tmp_path).run()
        assert r.outcome == Outcome.FAILED and "not a multicopter" in r.reason, r.reason
        assert not s.sim.armed and s.sim.missions.missions[0] == []


def test_a_vehicle_in_a_failsafe_mode_is_refused_before_arming(singapore, tmp_path):
    home = SPEC.home_map_m(singapore)
    config = SimConfig(speedup=30.0, home_map_m=(float(home[0]), float(home[1])))
    with start_simulated(singapore, config) as s:
        s.sim.rc_mode_switch("RTL")
        wait_until(lambda: s.vehicle.state.mode == "RTL", 5, "the mode in the heartbeat")
        r = procedure(s, singapore, home, tmp_path).run()
        assert r.outcome == Outcome.FAILED and "the vehicle is in RTL" in r.reason, r.reason
        assert not s.sim.armed and s.sim.missions.missions[0] == []


def test_a_crash_is_noticed_within_a_second(singapore, tmp_path):
    session, home = flight(singapore)
    with session as s:
        crashed_at = []
        approaching = threading.Event()

        def crash_on_the_approach():
            approaching.wait(60)
            s.sim.crash("hit a crane")  # what the map cannot know, as with a real vehicle
            crashed_at.append(time.monotonic())

        watcher = threading.Thread(target=crash_on_the_approach, daemon=True)
        watcher.start()
        on_transition = lambda t: t.state == "approach" and approaching.set()  # noqa: E731
        r = procedure(s, singapore, home, tmp_path, on_transition=on_transition).run()
        ended = time.monotonic()
        watcher.join(5)
        assert r.outcome == Outcome.FAILED and "crash" in r.reason and "hit a crane" in r.reason, r.reason
        assert crashed_at and ended - crashed_at[0] < 1.0  # in the approach or the scan
        assert "descending" not in states(r) and not s.sim.armed


def test_a_pilot_taking_over_is_noticed_and_not_fought(singapore, tmp_path):
    """An RC mode switch as the approach ends (the scan's download under way): the
    procedure stops as soon as a heartbeat shows the new mode and sends nothing more (a
    hold now would take the vehicle back from the pilot). The mode is known only from
    the 1 Hz heartbeat, which the lossy link can drop: the time is counted from the
    moment the ground station's telemetry shows it."""
    session, home = flight(singapore)
    with session as s:
        switched_at, seen_at = [], []
        approaching = threading.Event()

        def pilot_switches_to_loiter():
            approaching.wait(60)
            time.sleep(0.2)
            s.sim.rc_mode_switch("LOITER")
            switched_at.append(time.monotonic())
            deadline = time.monotonic() + 10
            while s.vehicle.state.mode != "LOITER" and time.monotonic() < deadline:
                time.sleep(0.01)
            seen_at.append(time.monotonic())

        watcher = threading.Thread(target=pilot_switches_to_loiter, daemon=True)
        watcher.start()
        released_at = []

        def on_transition(t):
            if t.state == "approach":
                approaching.set()
            if t.state == "released":
                released_at.append(time.monotonic())

        r = procedure(s, singapore, home, tmp_path, on_transition=on_transition).run()
        watcher.join(5)
        assert r.outcome == Outcome.TAKEN_OVER and "switched to LOITER" in r.reason, r.reason
        # a poll after the heartbeat (the FTP download runs the watch every 0.2 s; the log
        # written after it is not timed)
        assert switched_at and seen_at and released_at and released_at[0] - seen_at[0] < 1.0
        assert seen_at[0] - switched_at[0] < 3.0  # the sim's own heartbeats carried it
        assert states(r)[-2:] == ["released", "done"] and "hold" not in states(r)
        s.sim.rc_mode_switch("POSHOLD")  # the pilot flies on; nobody switches it back
        time.sleep(1.0)
        assert s.sim.mode.name == "POSHOLD" and s.sim.armed


def test_abort_at_the_approval_holds_over_the_perch(singapore, tmp_path):
    session, home = flight(singapore)
    with session as s:
        r = procedure(s, singapore, home, tmp_path, approve=lambda _r: False).run()
        assert r.outcome == Outcome.ABORTED and "did not approve" in r.reason
        assert "descending" not in states(r)
        wait_until(lambda: held(s.sim), 5, "the hold")
        roof = float(np.asarray(r.zone_centre_map_m)[2])
        assert s.sim.kin.position_m[2] > roof + SPEC.procedure.scan_height_m - 1.0


@pytest.mark.parametrize(
    "bad",
    [
        "scan_height_m = 40.0",
        'on_abort = "land"',
        "recheck_heights_m = [2.0]",
        "second_look_deg = 400.0",
        "turn_timeout_s = 0.0",
    ],
)
def test_bad_procedure_files_are_named(tmp_path, bad):
    from planning.errors import InputError

    text = (DATA / "procedures" / "parliament_house.toml").read_text()
    key = bad.split(" = ")[0]
    lines = [ln for ln in text.splitlines() if not ln.startswith(key)]
    i = lines.index("[procedure]")
    lines.insert(i + 1, bad)
    f = tmp_path / "p.toml"
    f.write_text("\n".join(lines).replace('"../osm/', f'"{DATA}/osm/'))
    with pytest.raises(InputError, match=key.split("_")[0]):
        load_procedure(f)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("home = [", "home = [95.0, 103.85] #", r"home \[95, 103.85\] is not a latitude, longitude"),
        ("home = [", "home = [1.40, 103.85] #", r"home lies 11.4 km off the map \(at most 2 km\)"),
        ("home = [", 'home = ["north", 1] #', "home is \\[lat, lon\\], two finite numbers"),
        ("poi = [", "poi_lcoal = [0, 0, 0]\npoi = [", "unknown key 'poi_lcoal'"),
        ("poi = [", "poi = [1.2841, 200.0, 0.0] #", r"poi \[1.2841, 200\] is not a latitude, longitude"),
    ],
)
def test_a_home_or_target_off_the_earth_or_the_map_is_named_before_connecting(
    singapore, tmp_path, old, new, message
):
    from planning.errors import InputError

    text = (DATA / "procedures" / "parliament_house.toml").read_text().replace('"../osm/', f'"{DATA}/osm/')
    assert old in text
    f = tmp_path / "p.toml"
    f.write_text(text.replace(old, new, 1))
    with pytest.raises(InputError, match=message):
        spec = load_procedure(f)
        spec.target(singapore)
        spec.home_map_m(singapore)
