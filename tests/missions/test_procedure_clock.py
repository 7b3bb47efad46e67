"""The procedure's timeouts and watch on an injected clock: minutes of the procedure's time
pass in milliseconds of the wall's, with a scripted vehicle instead of a simulator, and
each way out commands the hold and names why."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from types import SimpleNamespace

import pytest

from missions.autopilot import Autopilot
from missions.procedures.flight_watch import FlightWatch, LinkLost, StateTimeout, TakenOver, VehicleDown
from missions.procedures.procedure_file import load_procedure
from missions.procedures.state import Outcome, State
from planning.errors import VantageError
from tests.conftest import DATA

SPEC = load_procedure(DATA / "procedures" / "parliament_house.toml")


class FakeClock:
    """Time moves only when the procedure sleeps."""

    def __init__(self) -> None:
        self.t = 1000.0

    def monotonic(self) -> float:
        return self.t

    def sleep(self, seconds: float) -> None:
        self.t += seconds


@dataclass
class ScriptedVehicle:
    """A GPS-denied multicopter that does what it is told only as far as the test says: it
    takes the EKF origin it is given, arms, then climbs (or not) and never moves across;
    its heartbeat stops at ``link_dies_at_s``."""

    clock: FakeClock
    climbs: bool = True
    link_dies_at_s: float = math.inf
    mode: str = "STABILIZE"
    behaviour: str = ""
    armed: bool = False
    commands: list[str] = field(default_factory=list)
    autopilot: Autopilot = Autopilot.ARDUPILOT
    origin: tuple[float, float, float] = (math.nan, math.nan, math.nan)  # GPS-denied until set

    @property
    def state(self):
        age = max(0.0, self.clock.t - self.link_dies_at_s)
        up = 20.0 if (self.armed and self.climbs) else 0.0
        return SimpleNamespace(
            mav_type="MAV_TYPE_QUADROTOR",
            armed=self.armed,
            mode=self.mode,
            behaviour=self.behaviour,
            battery_pct=90.0,
            lat_deg=self.origin[0],
            lon_deg=self.origin[1],
            alt_amsl_m=self.origin[2],
            local_ned_m=(0.0, 0.0, -up),
            velocity_ned_m_s=(0.0, 0.0, 0.0),
            yaw_deg=0.0,
            yaw_rate_deg_s=0.0,
            boot_ms=int(self.clock.t * 1000),
            status_texts=[],
            landed_state="IN_AIR" if up else "ON_GROUND",
            link=SimpleNamespace(heartbeat_age_s=age),
        )

    def gcs_failsafe(self):
        return SimpleNamespace(describe=lambda: "RTL after 5 s without GCS heartbeats (FS_GCS_ENABLE 1)")

    def upload(self, mission, progress=None):
        self.commands.append("upload")

    def set_behaviour(self, behaviour: str):
        self.commands.append(behaviour)
        self.behaviour, self.mode = behaviour, behaviour.upper()

    def arm(self, force: bool = False):
        self.commands.append("arm")
        self.armed = True

    def mission_start(self):
        self.set_behaviour("auto")

    def hold(self):
        self.commands.append("hold")

    def return_to_launch(self):
        self.commands.append("rtl")

    def set_origin(self, lat_deg: float, lon_deg: float, alt_amsl_m: float):
        self.commands.append("origin")
        self.origin = (lat_deg, lon_deg, alt_amsl_m)

    def goto_local(self, *_a, **_k):
        pass


def fly(singapore, tmp_path, vehicle, clock, **params):
    params = replace(SPEC.procedure, **params)
    proc = SPEC.build(vehicle, singapore, tmp_path, lambda _r: True, params=params, clock=clock)
    started = time.perf_counter()
    result = proc.run()
    return result, time.perf_counter() - started


def test_a_take_off_that_never_climbs_times_out_on_the_procedures_clock_and_holds(singapore, tmp_path):
    clock = FakeClock()
    vehicle = ScriptedVehicle(clock, climbs=False)
    t0 = clock.t
    r, wall_s = fly(singapore, tmp_path, vehicle, clock, takeoff_timeout_s=60.0)
    assert r.outcome == Outcome.FAILED and "taking off: not done within 60 s" in r.reason, r.reason
    assert 60.0 <= clock.t - t0 < 61.0  # the procedure's minute passed ...
    assert wall_s < 20.0  # ... in far less of the wall's (planning included)
    assert vehicle.commands[-1] == "hold"
    states = [t.state for t in r.log]
    assert states.index(State.TAKEOFF) < states.index(State.HOLD)


def test_an_approach_that_never_arrives_ends_after_its_own_timeout(singapore, tmp_path):
    clock = FakeClock()
    vehicle = ScriptedVehicle(clock)
    r, _ = fly(singapore, tmp_path, vehicle, clock, approach_timeout_s=600.0)
    assert r.outcome == Outcome.FAILED and "approaching the scan point: not done within 600 s" in r.reason
    assert r.state_s[State.APPROACH] == pytest.approx(600.0, abs=0.2)  # timed on the injected clock
    assert vehicle.commands[-1] == "hold"


def test_a_heartbeat_that_stops_mid_flight_is_link_loss_named_with_the_failsafe(singapore, tmp_path):
    clock = FakeClock()
    vehicle = ScriptedVehicle(clock, link_dies_at_s=clock.t + 30.0)  # silent 30 s in
    r, _ = fly(singapore, tmp_path, vehicle, clock, link_timeout_s=3.0)
    assert r.outcome == Outcome.LINK_LOST, r.reason
    assert "no heartbeat for 3." in r.reason and "FS_GCS_ENABLE 1" in r.reason
    assert vehicle.commands[-1] == "hold"  # sent anyway: it may still get through


def test_the_watch_names_each_way_a_wait_ends():
    clock = FakeClock()
    vehicle = ScriptedVehicle(clock)
    watch = FlightWatch(vehicle, link_timeout_s=3.0, clock=clock)
    t0 = clock.t
    with pytest.raises(StateTimeout, match="waiting: not done within 120 s"):
        watch.wait("waiting", lambda s: False, 120.0)
    assert clock.t - t0 == pytest.approx(120.0, abs=0.06)
    vehicle.arm()
    vehicle.set_behaviour("guided")
    watch.took_off()
    watch.state("flying")  # a mode of the procedure's: seen as ours
    vehicle.mode, vehicle.behaviour = "LOITER", "hold"
    with pytest.raises(TakenOver, match="switched to LOITER"):
        watch.state("flying")
    vehicle.behaviour = "guided"
    vehicle.armed = False
    with pytest.raises(VehicleDown, match="disarmed while flying"):
        watch.state("flying")
    vehicle.link_dies_at_s = clock.t - 10.0
    with pytest.raises(LinkLost, match=r"no heartbeat for 10\.0 s"):
        watch.state("flying")


class _NotYet(VantageError):
    """What the link raises for ArduCopter's MAV_RESULT_FAILED: pre-arm checks, which pass."""

    may_pass = True


class _Never(VantageError):
    may_pass = False


@dataclass
class SlowToArmVehicle(ScriptedVehicle):
    """Refuses to arm ``refusals`` times (with ``refusal``), then arms."""

    refusals: int = 0
    refusal: type = _NotYet

    def arm(self, force: bool = False):
        self.commands.append("arm")
        if self.refusals > 0:
            self.refusals -= 1
            raise self.refusal("MAV_CMD_COMPONENT_ARM_DISARM: MAV_RESULT_FAILED")
        self.armed = True


def test_an_arming_refused_while_pre_arm_checks_settle_is_asked_again(singapore, tmp_path):
    clock = FakeClock()
    vehicle = SlowToArmVehicle(clock, climbs=False, refusals=3)
    r, _ = fly(singapore, tmp_path, vehicle, clock, takeoff_timeout_s=10.0)
    assert vehicle.commands.count("arm") == 4 and vehicle.armed
    assert "taking off" in r.reason, r.reason  # it got past arming
    asked_again = [t for t in r.log if t.state == State.ARMING and "asking again" in t.reason]
    assert len(asked_again) == 3 and "MAV_RESULT_FAILED" in asked_again[0].reason


def test_an_arming_that_never_passes_ends_after_its_timeout_naming_the_refusal(singapore, tmp_path):
    clock = FakeClock()
    vehicle = SlowToArmVehicle(clock, refusals=10_000)
    started = clock.t
    r, _ = fly(singapore, tmp_path, vehicle, clock, arm_timeout_s=20.0)
    assert r.outcome == Outcome.FAILED and "MAV_RESULT_FAILED" in r.reason, r.reason
    assert not vehicle.armed and 20 <= vehicle.commands.count("arm") <= 22
    assert clock.t - started < 60  # the procedure's 20 s, planning aside


def test_an_arming_refused_for_good_is_not_asked_again(singapore, tmp_path):
    clock = FakeClock()
    vehicle = SlowToArmVehicle(clock, refusals=1, refusal=_Never)
    r, _ = fly(singapore, tmp_path, vehicle, clock)
    assert r.outcome == Outcome.FAILED and "MAV_RESULT_FAILED" in r.reason, r.reason
    assert vehicle.commands.count("arm") == 1 and not vehicle.armed
