"""Perch and stare flown by real ArduCopter 4.0.7 SITL, the LiDAR payload riding along.

Each test has its own rig (``gcs.payload.rig``): SITL at the procedure's home, with a GPS
that drifts 5 m during the climb-out and a compass turned 5 degrees, so the autopilot's
own frame is off the map and only the roof-contour match recovers it; the payload on
SERIAL1 casts scans from SITL's truth and serves them as component 101. Truth comes from
the payload's record of SITL's SIMSTATE, which the GCS never reads. SITL's world is flat:
the landing is judged where the vehicle comes down through the roof's height.
"""

from __future__ import annotations

import json
import threading
from dataclasses import replace

import numpy as np
import pytest

from gcs.cli import main
from gcs.mock_links import FaultModel, UdpRelay
from gcs.sim.lidar import Drift
from gcs.vehicle import Vehicle
from missions.procedures.procedure_file import load_procedure
from missions.procedures.state import Outcome
from planning.city.load import load_city
from planning.geo import wrap_deg
from tests.conftest import require_sitl
from tests.gcs.sim.conftest import wait_until

PROCEDURE = "data/procedures/parliament_house.toml"
SPEC = load_procedure(PROCEDURE)
ARDUCOPTER_BRAKE, ARDUCOPTER_RTL = 17, 6  # HEARTBEAT custom_mode


@pytest.fixture()
def rig():
    from gcs.payload.rig import SitlRig

    require_sitl("copter")
    with SitlRig.start(PROCEDURE) as r:
        yield r
        r.check_alive()  # a payload that died mid-test says so, with its log


def _connect(url: str, rig) -> Vehicle:
    # heartbeats at 1 Hz of SITL's time (its GCS failsafe counts 5 s of its own time)
    return Vehicle.connect(url, wait_s=15.0, heartbeat_hz=rig.config.speedup)


def _procedure(vehicle, city, tmp_path, approve=lambda _r: True, check=None, params=None, watch=None):
    return SPEC.build(vehicle, city, tmp_path, approve, check=check, params=params, on_transition=watch)


def _states(result) -> list[str]:
    return [t.state for t in result.log]


def _last_mode(rig) -> int | None:
    samples, _ = rig.record()
    return samples[-1].custom_mode if samples else None


def test_vantage_run_on_arducopter_lands_within_0_3_m_by_sitls_truth(rig, tmp_path, capsys):
    """``vantage run PROCEDURE --connect URL --yes``, as an operator types it."""
    args = ["run", PROCEDURE, "--connect", rig.url, "--yes", "--json", "--out-dir", str(tmp_path)]
    code = main([*args, "--heartbeat-hz", f"{rig.config.speedup:g}"])
    r = json.loads(capsys.readouterr().out)
    assert code == 0 and r["outcome"] == Outcome.PERCHING, r["reason"]
    states = [t["state"] for t in r["log"]]
    for state in ("uploading", "arming", "takeoff", "approach", "scanning", "approval", "descending"):
        assert state in states
    assert states[-3:] == ["pointing", "perching", "done"]
    assert "FS_GCS_ENABLE 1" in r["link_loss"]
    _, scans = rig.record()
    for scan in scans:  # taken holding still
        assert scan["turned_during_deg"] < 2.0 and scan["moved_during_m"] < 0.5, scan
    # the autopilot's own frame was off the map by metres and degrees at the first scan ...
    home = SPEC.home_map_m(load_city(SPEC.map_path))
    drift = Drift(**scans[0]["drift"])
    zone_centre = np.asarray(r["zone_centre_map_m"])
    # where the vehicle would have gone, sent to the zone in the frame it believed it had
    unmatched = drift.to_map((zone_centre - home)[None])[0]
    assert np.hypot(*(unmatched[:2] - zone_centre[:2])) > 3.0
    assert abs(drift.yaw_deg) > 3.0
    # ... which the match recovered from the roof contours alone
    assert abs(r["match"]["yaw_deg"] - scans[-1]["drift"]["yaw_deg"]) < 1.0
    crossing = rig.roof_crossing(zone_centre[2])
    assert crossing is not None, "the vehicle never came down through the roof's height"
    error_m = float(np.hypot(*(crossing[:2] - zone_centre[:2])))
    assert error_m < 0.3, f"{error_m:.2f} m from the zone centre at the roof's height"
    assert (tmp_path / "procedure.json").is_file() and (tmp_path / "landing.png").is_file()


def test_a_rejected_match_never_descends_and_the_vehicle_is_left_holding(rig, singapore, tmp_path):
    """No match can pass (r_pa must be 99.9 %): the second look turns the real autopilot in
    GUIDED, scans again, and the run ends in a hold at the scan height."""
    check = replace(SPEC.check, match=replace(SPEC.check.match, r_pa_min=0.999))
    params = replace(SPEC.procedure, max_perches=1)
    with _connect(rig.url, rig) as v:
        r = _procedure(v, singapore, tmp_path, check=check, params=params).run()
        assert r.outcome == Outcome.FAILED and "r_pa" in r.reason, r.reason
        states = _states(r)
        assert "turning" in states and "second_look" in states
        assert "approval" not in states and "descending" not in states and "landing" not in states
        assert states[-2:] == ["hold", "done"]
        wait_until(lambda: _last_mode(rig) == ARDUCOPTER_BRAKE, 10, "BRAKE on the autopilot")
    samples, scans = rig.record()
    assert len(scans) == 2
    turn = abs(wrap_deg(scans[1]["true_heading_deg"] - scans[0]["true_heading_deg"]))
    assert abs(turn - SPEC.procedure.second_look_deg) < 5.0
    # each scan was taken holding still (ArduCopter swings through the asked heading: the
    # second scan had been started mid-turn before the procedure waited for the turn to end)
    for scan in scans:
        assert scan["turned_during_deg"] < 2.0 and scan["moved_during_m"] < 0.5, scan
    scan_z = scans[0]["true_map_m"][2]
    after_scan = [t for t in samples if t.boot_ms >= scans[0]["boot_ms"]]
    assert min(t.true_map_m[2] for t in after_scan) > scan_z - 1.5  # it never went down


def test_link_loss_on_the_approach_ends_in_arducopters_own_failsafe(rig, singapore, tmp_path):
    """The link goes dark both ways as the approach starts: the procedure can command
    nothing; the result names what ArduCopter does alone (FS_GCS_ENABLE 1: RTL), and it does."""
    port = int(rig.url.rsplit(":", 1)[1])
    with UdpRelay(("127.0.0.1", port), FaultModel(), back_sends=True) as relay:

        def cut(t) -> None:
            if t.state == "approach":
                relay.set_faults(FaultModel(drop=1.0))

        with _connect(f"udpout:127.0.0.1:{relay.front_port}", rig) as v:
            r = _procedure(v, singapore, tmp_path, watch=cut).run()
    assert r.outcome == Outcome.LINK_LOST, r.reason
    assert "RTL after 5 s without GCS heartbeats (FS_GCS_ENABLE 1)" in r.reason
    assert "scanning" not in _states(r) and "descending" not in _states(r)
    wait_until(lambda: _last_mode(rig) == ARDUCOPTER_RTL, 20, "ArduCopter's own RTL")


def test_an_abort_at_approval_holds_over_the_perch(rig, singapore, tmp_path):
    asked = threading.Event()

    def refuse(_request) -> bool:
        asked.set()
        return False

    with _connect(rig.url, rig) as v:
        r = _procedure(v, singapore, tmp_path, approve=refuse).run()
        assert asked.is_set(), f"{r.outcome}: {r.reason}"
        assert r.outcome == Outcome.ABORTED and "did not approve" in r.reason, r.reason
        assert "descending" not in _states(r) and _states(r)[-2:] == ["hold", "done"]
        wait_until(lambda: _last_mode(rig) == ARDUCOPTER_BRAKE, 10, "BRAKE on the autopilot")
        held_at = rig.truth_now().true_map_m
        t0 = rig.truth_now().boot_ms
        wait_until(lambda: rig.truth_now().boot_ms > t0 + 5000, 10, "5 s of SITL time")
        moved = rig.truth_now().true_map_m - held_at
        assert np.linalg.norm(moved) < 1.0  # holding over the perch, not descending
