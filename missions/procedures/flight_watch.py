"""What ends a procedure's wait at once, and how each ending is named: an abort, a lost
link, a disarm or a crash in the air, the vehicle switched to a mode of someone else's.
Every poll of the vehicle's state goes through ``FlightWatch.state``; ``wait`` polls it on
the procedure's clock until a condition holds or a timeout passes."""

from __future__ import annotations

import threading

from missions.autopilot import Autopilot
from missions.behaviour import Behaviour
from missions.procedures.clock import Clock
from missions.procedures.vehicle_protocol import VehicleLike
from planning.errors import ExitCode, VantageError

# what the procedure flies in; PX4 also loiters on its own when a mission ends
PROCEDURE_BEHAVIOURS = {Behaviour.AUTO, Behaviour.GUIDED, Behaviour.LAND, Behaviour.TAKEOFF}
PX4_OWN_MODES = {"LOITER"}
POLL_S = 0.05


class LinkLost(VantageError):
    exit_code = ExitCode.NO_VEHICLE


class Cancelled(VantageError):
    exit_code = ExitCode.CANCELLED


class StateTimeout(VantageError):
    exit_code = ExitCode.TIMEOUT


class TakenOver(VantageError):
    """The vehicle left the procedure's modes: someone else flies it now; command nothing."""

    exit_code = ExitCode.CANCELLED


class VehicleDown(VantageError):
    """The vehicle disarmed or declared an emergency in the air (a crash, a failsafe)."""

    exit_code = ExitCode.NOT_FEASIBLE


class FlightWatch:
    """The flags say where the flight is: ``airborne`` from the take-off on (a disarm is
    then a crash or a failsafe), ``landing`` (the disarm at the end is on purpose),
    ``hold_commanded`` while the procedure holds the vehicle itself to ask again."""

    def __init__(self, vehicle: VehicleLike, link_timeout_s: float, clock: Clock) -> None:
        self.vehicle, self.link_timeout_s, self.clock = vehicle, link_timeout_s, clock
        self.cancelled = threading.Event()
        self.airborne = False
        self.landing = False
        self.hold_commanded = False
        self.leaving_hold = False  # guided again, until a heartbeat shows it
        self.waiting_for = ""  # what the last poll was for: the TUI says it when a stage runs long
        self._in_our_mode = False  # seen flying in a mode of the procedure's since take-off
        self._seen_armed = False  # telemetry has shown the arming (a disarm before it is stale state)
        self._texts_before_flight: frozenset[str] = frozenset()  # status texts older than the take-off

    def took_off(self) -> None:
        """From now on a disarm, a crash text or a foreign mode ends the run."""
        self._texts_before_flight = frozenset(self.vehicle.state.status_texts)
        self.airborne = True

    def wait(self, what: str, predicate, timeout_s: float, tick=None):
        """Poll the vehicle's state until ``predicate``; every poll also watches for an
        abort, a lost link, and, once airborne, a disarm or an emergency (a crash: the
        simulator and ArduCopter both disarm), which end the wait at once."""
        deadline = self.clock.monotonic() + timeout_s
        while True:
            st = self.state(what)
            if predicate(st):
                return st
            if self.clock.monotonic() > deadline:
                raise StateTimeout(f"{what}: not done within {timeout_s:.0f} s")
            if tick is not None:
                tick()
            self.clock.sleep(POLL_S)

    def state(self, what: str):
        """The vehicle's state, unless the run must end: an abort, a lost link, a disarm in
        the air (raises)."""
        self.waiting_for = what
        if self.cancelled.is_set():
            raise Cancelled(f"cancelled while {what}")
        st = self.vehicle.state
        if st.link.heartbeat_age_s > self.link_timeout_s:
            raise LinkLost(f"no heartbeat for {st.link.heartbeat_age_s:.1f} s while {what}")
        self._seen_armed = self._seen_armed or (self.airborne and st.armed)
        if self._seen_armed and not st.armed and not self.landing:
            texts = "; ".join(st.status_texts[-3:])
            raise VehicleDown(f"the vehicle disarmed while {what} (crash or failsafe?): {texts}")
        if self.airborne and st.armed:
            self._check_mode(st.mode, st.behaviour, what)
        if self.airborne and not self.landing:
            # the crash text comes at once; the disarm shows only in the next 1 Hz HEARTBEAT
            crash = [
                t for t in st.status_texts if "crash" in t.lower() and t not in self._texts_before_flight
            ]
            if crash:
                raise VehicleDown(f"the vehicle reported a crash while {what}: {crash[-1]}")
        return st

    def _check_mode(self, mode: str, behaviour: Behaviour, what: str) -> None:
        """A switch from one of the procedure's modes to another (an RC switch, the TUI of
        another GCS, a failsafe's RTL) hands the vehicle to whoever made it. Only a change
        away from a mode seen since take-off counts: the heartbeat can still show the
        pre-arm mode for a second after the procedure's own switch. A hold is the
        procedure's own while it asks again, and until a heartbeat shows it guided after."""
        ours = behaviour in PROCEDURE_BEHAVIOURS or (
            self.vehicle.autopilot == Autopilot.PX4 and mode in PX4_OWN_MODES
        )
        if ours:
            self.leaving_hold = False
        ours = ours or (behaviour == Behaviour.HOLD and (self.hold_commanded or self.leaving_hold))
        if ours:
            self._in_our_mode = True
        elif behaviour and self._in_our_mode:
            raise TakenOver(f"the vehicle was switched to {mode} while {what} (not by the procedure)")
