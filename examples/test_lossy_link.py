"""A scripted mission test written with Vantage's pytest plugin, as a user writes one.

    pip install vantage    # the plugin comes with it (its pytest11 entry point)
    pytest examples/test_lossy_link.py

Only the plugin's fixtures (``vantage_sim``, ``wait_until``) and the documented API are
used: an upload verified through 20 % loss, arming and a take-off, a refusal that names
the vehicle's own reason, a NaN waypoint refused before anything is sent, a PX4 plane
connecting, and nothing left running after.
"""

import math
import threading

import pytest

from gcs.commands import CommandError
from gcs.mode_name import ModeName
from missions.autopilot import Autopilot
from missions.items import Mission, takeoff, waypoint
from missions.landed_state import LandedState
from planning.errors import InputError

HOME = (1.2841, 103.8515, 12.0)
THREADS_BEFORE = {t.ident for t in threading.enumerate()}


def survey(n: int = 20) -> Mission:
    items = [takeoff(HOME[0], HOME[1], 20.0)]
    items += [waypoint(HOME[0] + 1e-5 * i, HOME[1] + 2e-5 * i, 30.0) for i in range(n)]
    return Mission(tuple(items), home=HOME)


def test_an_upload_is_verified_through_20_percent_loss(vantage_sim):
    s = vantage_sim(loss=0.2, seed=3)
    r = s.vehicle.upload(survey())
    assert r.verified and r.items == 21
    # the simulator's own copy (the truth); ArduPilot keeps its home at seq 0 besides
    held = s.sim.missions.missions[0]
    assert len(held) == 22 and held[1].command == survey().items[0].command
    assert s.faults.drop == 0.2 and s.relay.stats["dropped"] > 0  # the loss was real


def test_arm_take_off_and_a_refusal_that_names_the_vehicles_reason(vantage_sim, wait_until):
    s = vantage_sim()
    with pytest.raises(CommandError) as refused:
        s.vehicle.takeoff(10.0)  # not armed yet
    assert refused.value.reason and refused.value.reason in str(refused.value)
    s.vehicle.set_mode("GUIDED")
    wait_until(lambda: s.vehicle.state.mode is ModeName.GUIDED, 5, "GUIDED in the heartbeat", s.vehicle)
    s.vehicle.arm()
    s.vehicle.takeoff(10.0)
    wait_until(lambda: s.vehicle.state.alt_rel_m > 8.0, 30, "the climb to 10 m", s.vehicle)
    assert s.vehicle.state.landed_state is LandedState.IN_AIR
    assert s.sim.true_position_m[2] > 8.0  # where it really is (the map frame: ground at 0)


def test_a_nan_waypoint_is_refused_before_anything_is_sent(vantage_sim):
    s = vantage_sim()
    with pytest.raises(InputError, match="must be finite"):
        waypoint(math.nan, HOME[1], 30.0)
    with pytest.raises(InputError, match="empty"):
        s.vehicle.upload(Mission((), home=HOME))  # would clear the vehicle's mission
    assert s.sim.missions.missions[0] == []


def test_a_px4_plane_connects(vantage_sim):
    s = vantage_sim(airframe="plane", autopilot="px4")
    assert s.vehicle.state.autopilot is Autopilot.PX4 and s.vehicle.state.mav_type.endswith("FIXED_WING")
    assert s.url.startswith("udpout:127.0.0.1:")  # where another program joins it


def test_nothing_is_left_running():
    left = [t.name for t in threading.enumerate() if t.ident not in THREADS_BEFORE and t.is_alive()]
    assert not left, left
