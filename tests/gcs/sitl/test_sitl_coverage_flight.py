"""The coverage mission that ``vantage plan coverage`` writes, flown by ArduPlane 4.0.7 SITL.

One UAV of ``data/scenarios/thesis_20m.toml``, SITL started at the scenario's origin. The
default plan (gimbal manager, IMAGE_START_CAPTURE) is refused before upload with the
options that work named; the fence's hazard circles cannot be FENCE_POINTs and are refused
until ``--fence-inclusion-only``; the plan made with ``--gimbal roi --camera v1`` uploads
verified (every camera and gimbal item stored as sent) and is flown: take-off, the loop's
waypoints in order (MISSION_CURRENT), and the loop again through DO_JUMP.
"""

from __future__ import annotations

import json
import time

import pytest

from gcs.cli import main
from gcs.link import Link
from gcs.mavlink import mavlink
from gcs.mission_transfer import MissionClient
from gcs.params import ParamClient
from gcs.sitl import Sitl
from gcs.vehicle import Vehicle
from missions.formats import read_mission_file
from planning.coverage.scenario import load_scenario
from tests.conftest import DATA, require_sitl
from tests.gcs.sim.conftest import wait_until

SCENARIO = DATA / "scenarios" / "thesis_20m.toml"


@pytest.fixture(scope="module")
def plans(tmp_path_factory):
    out = {}
    for name, extra in {"default": [], "roi": ["--gimbal", "roi", "--camera", "v1"]}.items():
        folder = tmp_path_factory.mktemp(name)
        assert main(["plan", "coverage", "--scenario", str(SCENARIO), "--missions", str(folder), *extra]) == 0
        out[name] = folder / "uav1.plan"
    return out


@pytest.fixture()
def plane_at_scenario():
    require_sitl("plane")
    frame = load_scenario(SCENARIO).city.frame
    lat, lon = frame.origin_lat_deg, frame.origin_lon_deg
    with Sitl.start("plane", speedup=10, home=(lat, lon, 10.0, 0.0)) as sitl:
        sitl.wait_ready()
        yield sitl


def _upload(plan, url, *extra) -> tuple[int, dict]:
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["mission", "upload", str(plan), "--type", "all", "--connect", url, "--json", *extra])
    return code, json.loads(buf.getvalue())


def test_coverage_mission_flown_by_arduplane(plans, plane_at_scenario, capsys):
    url = plane_at_scenario.url
    # the default plan: refused before anything is sent, with the options that work
    code, out = _upload(plans["default"], url, "--fence-inclusion-only")
    assert code == 6 and "nothing was sent" in out["error"]
    assert "--gimbal roi" in out["error"] and "--camera v1" in out["error"]
    with Link.open(url) as link:  # not even the fence, which would go first, was sent
        assert ParamClient(link, link.wait_vehicle(10.0)).get("FENCE_TOTAL") == 0
    # the hazards' exclusion circles cannot be FENCE_POINTs: refused, naming the option
    code, out = _upload(plans["roi"], url)
    assert code == 6 and "--fence-inclusion-only" in out["error"]

    code, out = _upload(plans["roi"], url, "--fence-inclusion-only")
    assert code == 0 and out["verified"], out
    assert out["protocols"] == {"fence": "FENCE_POINT", "mission": "mission"}

    mission = read_mission_file(plans["roi"])["mission"]
    # wire seqs (ArduPilot's home is seq 0): the loop's waypoints and the DO_JUMP
    nav = [k + 1 for k, i in enumerate(mission.items) if i.command == mavlink.MAV_CMD_NAV_WAYPOINT]
    jump = next(k + 1 for k, i in enumerate(mission.items) if i.command == mavlink.MAV_CMD_DO_JUMP)
    assert mission.items[jump - 1].param1 + 1 == nav[0]  # the jump goes back to the loop's start

    with Vehicle.connect(url, stream_hz=4.0) as v:
        held = MissionClient(v.link, v.info).download()
        kinds = {i.name for i in held.items}
        assert {"DO_SET_ROI", "DO_DIGICAM_CONTROL", "DO_JUMP"} <= kinds
        sub = v.link.subscribe({"MISSION_CURRENT"})
        v.set_mode("AUTO")
        wait_until(lambda: _try_arm(v), 60, "arming in AUTO", poll_s=1.0)
        currents: list[int] = []
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and currents.count(nav[0]) < 2:
            msg = sub.get(0.5)
            if (
                msg is not None
                and msg.get_srcSystem() == v.info.system_id
                and (not currents or currents[-1] != msg.seq)
            ):
                currents.append(msg.seq)
        v.link.unsubscribe(sub)
        assert plane_at_scenario.alive()
        # before AUTO takes its first item ArduPlane may still report seq 0 (home) as current
        flown = currents[next((k for k, c in enumerate(currents) if c != 0), len(currents)) :]
        assert flown and flown[0] == 1 and v.state.alt_rel_m > 10, currents  # took off
        first_lap = currents[currents.index(nav[0]) : currents.index(nav[0], currents.index(nav[0]) + 1)]
        laps_navs = [s for s in first_lap if s in nav]
        assert laps_navs == sorted(laps_navs) and len(laps_navs) >= 0.8 * len(nav), (first_lap, nav)
        assert currents.count(nav[0]) >= 2  # the DO_JUMP took it round again


def _try_arm(v: Vehicle) -> bool:
    try:
        v.arm()
        return True
    except Exception:
        return False
