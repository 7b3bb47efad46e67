"""Perch-and-stare, end to end (thesis ch. 3 + 4): plan a perch, fly over it, scan, find the
landing zone in the scan by matching roof contours to the offline map, ask the operator,
descend onto the zone in the vehicle's own frame (checking again on the way down), land,
and point the camera at the target.

States, in order: planning, origin, uploading, arming, takeoff, approach, scanning,
checking, approval, descending, rechecking, landing, pointing, perching. Every wait has
a timeout and a failure transition. A scan that does not localize is followed by a
second look (turning, second_look): the vehicle turns in the hover, scans again, and the
two scans are checked as one. A rejected match, an infeasible zone or a verdict
that flips on the way down moves on to the next ranked perch (flown to in guided mode,
on the frame the last accepted match gave). A re-check that moves the zone beyond
tolerance, or one that cannot localize from lower down, stops in a hold and asks again
(with the first verdict). Link loss (no heartbeat for
``link_timeout_s``), an abort or a refusal puts the vehicle in a hold (or RTL, as
configured) and ends the run: never an unconfirmed descent. Each transition is logged
with its reason and time.
"""

from __future__ import annotations

import contextlib
import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import shapely

from missions.autopilot import Autopilot
from missions.behaviour import Behaviour
from missions.landed_state import LandedState
from missions.procedures.clock import SYSTEM_CLOCK, Clock
from missions.procedures.flight_watch import (
    Cancelled,
    FlightWatch,
    LinkLost,
    StateTimeout,
    TakenOver,
)
from missions.procedures.frame_estimate import FrameEstimate
from missions.procedures.journal import Journal, Transition
from missions.procedures.landing_zone import zone_for_perch
from missions.procedures.params import AbortAction, ProcedureParams
from missions.procedures.perch_mission import perch_leg
from missions.procedures.state import Outcome, State
from missions.procedures.vehicle_protocol import VehicleLike
from perception.cloud import read_cloud
from perception.localizability import predict_localization
from perception.params import BandReference
from perception.pipeline import LandingCheckParams, LandingReport, check_landing
from perception.rehearsal import rehearse
from perception.scan_geometry import ScanGeometry
from planning.city.model import City
from planning.errors import ExitCode, InputError, VantageError
from planning.geo import LocalFrame, wrap_deg
from planning.perch.params import PerchParams
from planning.perch.planner import plan_perch
from planning.perch.result import Perch

ARRIVED_SPEED_M_S = 0.3
ON_GROUND_STATES = (LandedState.ON_GROUND, LandedState.UNDEFINED)
SETTLED_SPEED_M_S = 0.1  # still, over the zone, before the landing command
SETPOINT_RESEND_S = 0.2  # PX4 leaves OFFBOARD when setpoints come slower than 2 Hz
ORIGIN_RESEND_S = 1.0
YAW_TOLERANCE_DEG = 3.0  # facing the asked heading, for a scan whose sweep turns with the vehicle
# ... and no longer turning: ArduCopter swings through the asked heading at 80 deg/s and
# overshoots by 13 deg (SITL); a scan started on the way through was cast mid-turn
YAW_SETTLED_DEG_S = 2.0


class PreflightFailed(VantageError):
    """A check before anything is sent failed; the vehicle was not touched."""

    exit_code = ExitCode.NOT_FEASIBLE


MULTICOPTER_TYPES = {
    "MAV_TYPE_QUADROTOR",
    "MAV_TYPE_HEXAROTOR",
    "MAV_TYPE_OCTOROTOR",
    "MAV_TYPE_TRICOPTER",
    "MAV_TYPE_COAXIAL",
    "MAV_TYPE_HELICOPTER",
    "MAV_TYPE_DECAROTOR",
    "MAV_TYPE_DODECAROTOR",
}


class NextPerch(Exception):
    """This perch will not do (reason in args); try the next one."""


@dataclass(frozen=True)
class ApprovalRequest:
    """What the operator decides on: the perch, the match and the zone's verdict."""

    perch_rank: int
    perch: Perch
    report: LandingReport
    zone_centre_local_m: tuple[float, float, float]
    again: bool = False  # asked again after a re-check moved the zone
    moved_m: float = 0.0


@dataclass
class ProcedureResult:
    outcome: Outcome = Outcome.FAILED
    reason: str = ""
    log: list[Transition] = field(default_factory=list)
    perch_rank: int | None = None
    perch: dict | None = None
    zone_map: list[list[float]] | None = None
    match: dict | None = None
    zone: dict | None = None
    checks: list[dict] = field(default_factory=list)
    landed_local_m: list[float] | None = None
    landed_map_m: list[float] | None = None  # the GCS's estimate, through the match
    zone_centre_map_m: list[float] | None = None
    state_s: dict[str, float] = field(default_factory=dict)
    link_loss: str | None = None  # what the vehicle does by itself if the GCS goes silent

    def with_failsafe(self, reason: str) -> str:
        """``reason``, and what the vehicle's own GCS failsafe does (read before take-off)."""
        if self.link_loss is None:
            return reason
        return f"{reason}; the vehicle's own GCS failsafe: {self.link_loss}"

    def as_dict(self) -> dict:
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "link_loss": self.link_loss,
            "perch_rank": self.perch_rank,
            "perch": self.perch,
            "zone_map": self.zone_map,
            "zone_centre_map_m": self.zone_centre_map_m,
            "match": self.match,
            "zone": self.zone,
            "checks": self.checks,
            "landed_local_m": self.landed_local_m,
            "landed_map_m": self.landed_map_m,
            "state_s": {k: round(v, 2) for k, v in self.state_s.items()},
            "log": [t.as_dict() for t in self.log],
        }


def roof_band_m(roof_z_m: float, sensor_z_m: float) -> tuple[float, float]:
    """The altitude band of the roofs a scan over a perch should outline: every roof below
    the LiDAR can be in it, the perch's and its neighbours' (one frame for both heights)."""
    return 3.0, max(roof_z_m + 5.0, sensor_z_m - 1.0)


def local_enu(state) -> np.ndarray:
    n, e, d = state.local_ned_m
    return np.array([e, n, -d], float)


def believed_geodetic(
    local_enu_m: np.ndarray, origin: LocalFrame | None, state, frame: FrameEstimate, city: City
) -> tuple[float, float, float]:
    """Where the vehicle would go for a point of its own frame, in its own lat/lon: the
    ROI must be given in the (drifted) belief, not the map's truth. GPS-denied it is the
    ``origin`` the procedure set; otherwise the vehicle's reported global position beside
    its local one (the EKF's own tie between the two, drift and all); failing both, the
    map's, through the procedure's ``frame`` estimate."""
    if origin is not None:
        lat, lon, alt = origin.to_geodetic(local_enu_m)
        return float(lat), float(lon), float(alt)
    st = state
    if all(map(math.isfinite, (st.lat_deg, st.lon_deg, st.alt_amsl_m, *st.local_ned_m))):
        here = LocalFrame(st.lat_deg, st.lon_deg, st.alt_amsl_m)
        lat, lon, alt = here.to_geodetic(np.asarray(local_enu_m, float) - local_enu(st))
        return float(lat), float(lon), float(alt)
    lat, lon, alt = city.frame.to_geodetic(frame.to_map(np.asarray(local_enu_m, float)))
    return float(lat), float(lon), float(alt)


class PerchAndStare:
    def __init__(
        self,
        vehicle: VehicleLike,
        city: City,
        target,
        home_map_m,
        work_dir: str | Path,
        approve: Callable[[ApprovalRequest], bool],
        *,
        perch_params: PerchParams | None = None,
        check_params: LandingCheckParams | None = None,
        params: ProcedureParams | None = None,
        on_transition: Callable[[Transition], None] | None = None,
        clock: Clock = SYSTEM_CLOCK,
    ) -> None:
        self.vehicle, self.city, self.target = vehicle, city, target
        self.home_m = np.asarray(home_map_m, float)
        self.work_dir = Path(work_dir)
        self.approve = approve
        self.perch_params = perch_params or PerchParams()
        self.check_params = check_params or LandingCheckParams()
        self.params = params or ProcedureParams()
        self.frame = FrameEstimate.nominal(self.home_m)
        self.result = ProcedureResult()
        self.clock = clock
        self.journal = Journal(self.result.log, self.result.state_s, clock, on_transition)
        self.watch = FlightWatch(vehicle, self.params.link_timeout_s, clock)
        self._origin: LocalFrame | None = None
        self._scans = 0
        self._rehearsed = False
        self._last_scan: tuple[np.ndarray, ScanGeometry] | None = None  # (cloud, geometry)
        self.last_check: tuple[np.ndarray, LandingReport] | None = None
        self._target: tuple[float, float, float, float | None] | None = None  # last guided target, NED
        self._target_sent_at = 0.0

    # --- control ---------------------------------------------------------------------------
    def cancel(self) -> None:
        """Abort from another thread (the TUI's Abort): the run ends in a hold or RTL."""
        self.watch.cancelled.set()

    # --- the run ---------------------------------------------------------------------------
    def run(self) -> ProcedureResult:
        """Fly the procedure. Every way out commands the vehicle: an abort, a lost link, a
        refusal, Ctrl-C (KeyboardInterrupt; ``vantage run`` turns SIGTERM and a closed
        terminal into one) and an unexpected error each end in ``on_abort`` (hold or RTL),
        with the result filled in for the log, and return instead of raising."""
        try:
            self._run()
        except LinkLost as exc:
            self._safe_stop(Outcome.LINK_LOST, self.result.with_failsafe(str(exc)))
        except TakenOver as exc:
            # commanding a hold now would take the vehicle back from whoever has it
            self.result.outcome, self.result.reason = (
                Outcome.TAKEN_OVER,
                f"{exc}; the procedure commands nothing more",
            )
            self.journal.go(State.RELEASED, self.result.reason)
        except Cancelled as exc:
            self._safe_stop(Outcome.ABORTED, str(exc))
        except KeyboardInterrupt:
            self._safe_stop(
                Outcome.ABORTED, f"interrupted by the operator while {self.journal.state or 'starting'}"
            )
        except (VantageError, OSError) as exc:
            # a command that found no answer because the link died is link loss, not a refusal
            lost = self.vehicle.state.link.heartbeat_age_s > self.params.link_timeout_s
            if lost:
                self._safe_stop(Outcome.LINK_LOST, self.result.with_failsafe(str(exc)))
            else:
                self._safe_stop(Outcome.FAILED, str(exc))
        except Exception as exc:  # a bug must still leave the vehicle commanded
            self._safe_stop(
                Outcome.FAILED, f"unexpected {type(exc).__name__} while {self.journal.state}: {exc}"
            )
        finally:
            self.journal.go(State.DONE, self.result.reason)
        return self.result

    def _safe_stop(self, outcome: Outcome, reason: str) -> None:
        """Hold (or RTL); a refusal or a dead link is reported, never raised over the cause."""
        self.result.outcome, self.result.reason = outcome, reason
        action = State.RTL if self.params.on_abort == AbortAction.RTL else State.HOLD
        st = self.vehicle.state
        if not st.armed and st.landed_state in ON_GROUND_STATES:
            return
        try:
            self.vehicle.return_to_launch() if action == State.RTL else self.vehicle.hold()
            self.journal.go(action, f"{outcome}: {reason}")
        except (VantageError, OSError) as exc:
            self.journal.go(action, f"{outcome}: {reason}; could not command {action}: {exc}")

    def _run(self) -> None:
        p = self.params
        self.journal.go(State.PLANNING, f"{self.target.kind} target")
        plan = plan_perch(self.city, self.target, self.perch_params)
        perches = plan.perches[: 3 * p.max_perches]  # ~50 ms a prediction
        perches = (self._ranked_by_localization(perches) if p.rank_by_localization else perches)[
            : p.max_perches
        ]
        self.journal.go(State.PLANNING, f"{len(plan.perches)} perches, trying up to {len(perches)}")
        self._preflight()
        self._set_origin_if_needed()
        reasons = []
        for rank, perch in enumerate(perches, 1):
            try:
                self._try_perch(rank, perch)
                return
            except NextPerch as exc:
                reasons.append(f"perch {rank}: {exc}")
                self.journal.go(State.NEXT_PERCH, str(exc))
        raise _NoPerch("; ".join(reasons) or "no perch")

    def _ranked_by_localization(self, perches: list[Perch]) -> list[Perch]:
        """The perches whose scan the map predicts to localize first, in the planner's order,
        then the others (``perception.localizability``): the vehicle is not flown first to
        a roof whose outline is one straight wall or has a twin nearby."""
        good, poor = [], []
        for rank, perch in enumerate(perches, 1):
            roof_z = float(self.city.top_m[perch.building_index])
            hover = np.array([*perch.position_m[:2], roof_z + self.params.scan_height_m])
            band = roof_band_m(roof_z, hover[2])
            m = predict_localization(
                self.city, hover, band, self.check_params.search_radius_m, self.check_params.match
            )
            (good if m.accepted else poor).append(perch)
            if not m.accepted:
                self.journal.go(
                    State.PLANNING, f"perch {rank} is predicted not to localize ({m.reason}): tried last"
                )
        return good + poor

    def _preflight(self) -> None:
        """Refuse, before anything is sent, a vehicle this procedure must not fly: not a
        multicopter, already armed, on a stale link, in a returning or landing mode (a
        failsafe, another operator), low on battery, or (when it knows its
        global position) standing elsewhere than the procedure's home, from where every
        leg is planned. Each failed check is named."""
        p, st = self.params, self.vehicle.state
        failed = []
        if st.mav_type and st.mav_type not in MULTICOPTER_TYPES:
            failed.append(
                f"the vehicle is a {st.mav_type.removeprefix('MAV_TYPE_').lower()}, not a multicopter"
            )
        if st.armed:
            failed.append("the vehicle is already armed (the procedure starts on the ground)")
        if st.link.heartbeat_age_s > p.link_timeout_s:
            failed.append(f"no heartbeat for {st.link.heartbeat_age_s:.1f} s")
        ours = st.behaviour == getattr(self.vehicle, "commanded_behaviour", None)
        if st.behaviour in (Behaviour.RTL, Behaviour.LAND) and not ours:
            failed.append(
                f"the vehicle is in {st.mode} (a failsafe, or another operator's command): clear it first"
            )
        if math.isfinite(st.battery_pct) and st.battery_pct < p.min_battery_pct:
            failed.append(f"battery {st.battery_pct:.0f} % is below {p.min_battery_pct:.0f} %")
        if math.isfinite(st.lat_deg) and math.isfinite(st.lon_deg):
            here = self.city.frame.to_local(st.lat_deg, st.lon_deg, 0.0)
            off = float(np.hypot(here[0] - self.home_m[0], here[1] - self.home_m[1]))
            if off > p.home_tolerance_m:
                failed.append(
                    f"the vehicle reports a position {off:.0f} m from the procedure's home "
                    f"(more than {p.home_tolerance_m:.0f} m): move it there or correct [vehicle] home"
                )
        if failed:
            raise PreflightFailed("pre-flight: " + "; ".join(failed))
        if st.behaviour in (Behaviour.RTL, Behaviour.LAND):  # disarmed, and left there by this GCS's command
            self.journal.go(State.PLANNING, f"the vehicle is in {st.mode} from this GCS's own command")
        self.journal.go(
            State.PLANNING, "pre-flight checks passed (multicopter, disarmed, link, mode, battery, home)"
        )
        # on a lost link nothing the GCS sends arrives: the vehicle's own failsafe is what happens
        failsafe = self.vehicle.gcs_failsafe()
        self.result.link_loss = failsafe.describe()
        self.journal.go(State.PLANNING, f"on link loss the vehicle does: {self.result.link_loss}")

    def _set_origin_if_needed(self) -> None:
        if not all(map(math.isfinite, self.vehicle.state.local_ned_m)):
            self.journal.go(State.PLANNING, "waiting for the vehicle's first local position")
        st = self.watch.wait(
            "waiting for a local position", lambda s: all(map(math.isfinite, s.local_ned_m)), 10
        )
        lat, lon, alt = (float(v) for v in self.city.frame.to_geodetic(self.home_m))
        if not math.isfinite(st.lat_deg):
            self.journal.go(State.ORIGIN, "no global position (GPS-denied): setting the EKF origin at home")
            self.vehicle.set_origin(lat, lon, alt)
            self._origin = LocalFrame(lat, lon, alt)
            sent = [self.clock.monotonic()]

            def resend() -> None:  # SET_GPS_GLOBAL_ORIGIN has no answer: a lost one is sent again
                if self.clock.monotonic() - sent[0] > ORIGIN_RESEND_S:
                    self.vehicle.set_origin(lat, lon, alt)
                    sent[0] = self.clock.monotonic()

            self.watch.wait("waiting for the origin", lambda s: math.isfinite(s.lat_deg), 10, resend)

    def _try_perch(self, rank: int, perch: Perch) -> None:
        p = self.params
        roof_z = float(self.city.top_m[perch.building_index])
        zone = zone_for_perch(self.city, perch.building_index, perch.position_m[:2], p.zone_side_m)
        leg = perch_leg(
            self.city, self.home_m, perch.position_m, roof_z, p.scan_height_m, p.corridor_m,
            p.transit_margin_m, p.max_altitude_m,
        )  # fmt: skip
        r = self.result
        r.perch_rank, r.perch = rank, perch.as_dict(self.city.frame)
        r.zone_map = np.round(zone, 3).tolist()
        centre_map = np.append(zone.mean(axis=0), roof_z)
        r.zone_centre_map_m = np.round(centre_map, 3).tolist()
        if rank == 1 and not self._flying():
            self._fly_mission(leg)
        else:
            self._fly_guided(leg)
        report, centre_local = self._scan_and_check(perch, zone, roof_z, State.SCANNING)
        if (report.match is None or not report.match.accepted) and p.second_look_deg:
            report, centre_local = self._second_look(perch, zone, roof_z, report)
        if not report.land:
            raise NextPerch(report.reason)
        self.journal.go(State.APPROVAL, f"zone {report.reason}; waiting for the operator")
        if not self._ask(ApprovalRequest(rank, perch, report, tuple(centre_local))):
            raise Cancelled("the operator did not approve the descent")
        self._descend(rank, perch, zone, roof_z, centre_local, report)

    def _flying(self) -> bool:
        st = self.vehicle.state
        return st.armed and st.landed_state not in ON_GROUND_STATES

    # --- flying ----------------------------------------------------------------------------
    def _fly_mission(self, leg) -> None:
        p = self.params
        if not self._rehearsed:  # on the ground, so the first check in flight costs a warm one's
            self._rehearse(leg.scan_point_m[:2])
        self.journal.go(State.UPLOADING, f"{len(leg.mission)} items, transit at {leg.transit_z_m:.0f} m")
        self.vehicle.upload(leg.mission)  # a failed transfer raises, the vehicle's mission kept
        self.journal.go(State.ARMING, "mission verified on the vehicle")
        if self.vehicle.autopilot == Autopilot.ARDUPILOT:
            self.vehicle.set_behaviour(Behaviour.GUIDED)  # ArduCopter does not arm in AUTO
        self._arm()
        self.vehicle.mission_start()
        self.journal.go(State.TAKEOFF, "armed, mission started")
        self.watch.took_off()
        self.watch.wait("taking off", lambda s: s.armed and -s.local_ned_m[2] > 1.0, p.takeoff_timeout_s)
        target = self.frame.to_local(leg.scan_point_m)
        self.journal.go(State.APPROACH, f"to the scan point {np.round(target, 1).tolist()} (vehicle frame)")
        self._wait_at(target, "approaching the scan point", p.approach_timeout_s)

    def _rehearse(self, centre_map_xy) -> None:
        """The landing check rehearsed before take-off (``perception.rehearsal``). Not
        during the approach: its first call imports Open3D, which holds the interpreter
        for half a second, and the procedure's watch must answer a pilot's takeover at
        once while the vehicle flies."""
        self._rehearsed = True
        try:
            seconds = rehearse(self.city, centre_map_xy, self.check_params)
        except Exception as exc:  # a rehearsal that fails costs only a cold first check
            self.journal.go(State.PLANNING, f"the check's rehearsal failed ({type(exc).__name__}: {exc})")
            return
        note = f"the landing check rehearsed on the map ({seconds:.2f} s): it starts warm"
        self.journal.go(State.PLANNING, note)

    def _arm(self) -> None:
        """Arm, asking again once a second while the autopilot refuses for a reason that may
        pass (``may_pass``: its pre-arm checks), up to ``arm_timeout_s``; a refusal for good,
        or the last one past the timeout, ends the procedure naming it."""
        deadline = self.clock.monotonic() + self.params.arm_timeout_s
        while True:
            try:
                self.vehicle.arm()
                return
            except VantageError as exc:
                if not getattr(exc, "may_pass", False) or self.clock.monotonic() >= deadline:
                    raise
                self.journal.go(State.ARMING, f"arming refused ({exc}); asking again")
                resume = self.clock.monotonic() + 1.0
                self.watch.wait("waiting to arm", lambda _s, t=resume: self.clock.monotonic() >= t, 2.0)

    def _fly_guided(self, leg) -> None:
        """To the next perch on the best frame known: up to transit, across, down to scan."""
        p = self.params
        here = local_enu(self.vehicle.state)
        self._enter_guided(here)
        scan_local = self.frame.to_local(leg.scan_point_m)
        transit_z = leg.transit_z_m - self.frame.home_z_m
        self.journal.go(State.APPROACH, f"guided to the next perch via {transit_z:.0f} m")
        for point in (
            np.array([here[0], here[1], transit_z]),
            np.array([scan_local[0], scan_local[1], transit_z]),
            scan_local,
        ):
            self._goto(point, "approaching the next perch", p.approach_timeout_s)

    def _enter_guided(self, hold_local: np.ndarray) -> None:
        """Setpoints first, then the mode: PX4 refuses OFFBOARD without a setpoint stream
        already flowing (ArduPilot ignores setpoints outside GUIDED, so it costs nothing)."""
        for _ in range(3):
            self.vehicle.goto_local(hold_local[1], hold_local[0], -hold_local[2])
            self.clock.sleep(SETPOINT_RESEND_S / 2)
        self.vehicle.set_behaviour(Behaviour.GUIDED)
        self.watch.leaving_hold, self.watch.hold_commanded = self.watch.hold_commanded, False

    def _hold_here(self) -> None:
        """The procedure's own hold while it asks the operator again (not a takeover)."""
        self.watch.hold_commanded = True
        self.vehicle.hold()

    def _goto(
        self,
        target_local: np.ndarray,
        what: str,
        timeout_s: float,
        yaw_deg: float | None = None,
        tolerance_m: float | None = None,
    ) -> None:
        self._target = (target_local[1], target_local[0], -target_local[2], yaw_deg)
        self._target_sent_at = 0.0
        self._hold_target()
        self._wait_at(target_local, what, timeout_s, self._hold_target, yaw_deg, tolerance_m)

    def target_offset_m(self) -> float | None:
        """How far the vehicle is from the guided target it was last sent (its own frame,
        metres; None before one): what a long ``settling`` waits on, to the decimetre."""
        if self._target is None:
            return None
        n, e, d, _ = self._target
        here = np.asarray(self.vehicle.state.local_ned_m, float)
        offset = float(np.linalg.norm(here - np.array([n, e, d])))
        return offset if math.isfinite(offset) else None

    def _hold_target(self) -> None:
        """Send the last guided target again (a setpoint may be lost; PX4's OFFBOARD also
        wants a stream); nothing after a mission flight, which holds by itself."""
        if self._target is None or self.clock.monotonic() - self._target_sent_at <= SETPOINT_RESEND_S:
            return
        n, e, d, yaw_deg = self._target
        self.vehicle.goto_local(n, e, d, yaw_deg=yaw_deg)
        self._target_sent_at = self.clock.monotonic()

    def _wait_at(
        self,
        target_local: np.ndarray,
        what: str,
        timeout_s: float,
        tick=None,
        yaw_deg: float | None = None,
        tolerance_m: float | None = None,
    ) -> None:
        """Until within ``tolerance_m`` (default ``arrive_tolerance_m``) and slow: under
        ``ARRIVED_SPEED_M_S``, or ``SETTLED_SPEED_M_S`` where a tighter tolerance is asked."""
        tol = tolerance_m if tolerance_m is not None else self.params.arrive_tolerance_m
        slow = ARRIVED_SPEED_M_S if tolerance_m is None else SETTLED_SPEED_M_S

        def there(s) -> bool:
            speed = (
                float(np.linalg.norm(s.velocity_ned_m_s))
                if all(map(math.isfinite, s.velocity_ned_m_s))
                else 9
            )
            settled = not abs(s.yaw_rate_deg_s) >= YAW_SETTLED_DEG_S  # NaN (not reported): settled
            facing = yaw_deg is None or (abs(wrap_deg(s.yaw_deg - yaw_deg)) < YAW_TOLERANCE_DEG and settled)
            return float(np.linalg.norm(local_enu(s) - target_local)) < tol and speed < slow and facing

        self.watch.wait(what, there, timeout_s, tick)

    # --- sensing ---------------------------------------------------------------------------
    def _second_look(self, perch: Perch, zone: np.ndarray, roof_z: float, first: LandingReport):
        """Turn in the hover by ``second_look_deg`` and scan again; check the two scans as one."""
        p = self.params
        st = self.vehicle.state
        yaw = (st.yaw_deg + p.second_look_deg) % 360
        self.journal.go(
            State.TURNING,
            f"the scan did not localize ({first.reason}); turning to {yaw:.0f} deg to look again",
        )
        here = local_enu(st)
        self._enter_guided(here)  # the first perch is reached in a mission (AUTO)
        try:
            self._goto(here, "turning for the second look", p.turn_timeout_s, yaw_deg=yaw)
        except StateTimeout as exc:  # a vehicle that does not fly a target's yaw: one look only
            self.journal.go(State.TURNING, f"no second look: {exc}")
            return first, None
        return self._scan_and_check(perch, zone, roof_z, State.SECOND_LOOK, merge_with=self._last_scan)

    def _settle(self, what: str, resend=None) -> None:
        """Hover ``scan_settle_s`` of the vehicle's own clock (ATTITUDE.time_boot_ms; the
        wall's where it reports none), the position target kept, before a scan."""
        settle_ms = self.params.scan_settle_s * 1000.0
        if settle_ms <= 0:
            return
        start = self.vehicle.state.boot_ms
        wall_start = self.clock.monotonic()

        def settled(s) -> bool:
            if start >= 0 and s.boot_ms >= 0:
                return s.boot_ms - start >= settle_ms or s.boot_ms < start  # (a reboot: go on)
            return (self.clock.monotonic() - wall_start) * 1000.0 >= settle_ms

        # a slow or stalled vehicle clock still ends the wait: the wall's time, ten-fold
        self.watch.wait(what, settled, max(10 * self.params.scan_settle_s, 1.0), resend)

    def _scan_and_check(self, perch: Perch, zone: np.ndarray, roof_z: float, state: State, merge_with=None):
        self._settle(f"{state}: settling before the scan", self._hold_target)
        self.journal.go(state, "LiDAR scan requested")
        self._scans += 1
        files = self.vehicle.capture_scan(
            self.work_dir / f"scan_{self._scans:02d}",
            self.params.scan_timeout_s,
            watch=lambda: self._scan_watch(state),
        )
        self.watch.state(state)
        cloud = read_cloud(files.cloud)
        meta = files.meta
        sensor = ScanGeometry(
            tuple(float(v) for v in meta["sensor_local_m"]),
            meta.get("scanner_yaw_deg"),
            float(meta.get("tilt_max_deg", 40.0)),
            float(meta.get("range_max_m", 30.0)),
        )
        self.journal.go(State.CHECKING, f"{len(cloud)} points downloaded ({files.cloud.name})")
        xyz, merged = cloud.xyz, False
        self._last_scan = (xyz, sensor)
        if merge_with is not None:
            try:
                sensor = ScanGeometry.merged([merge_with[1], sensor])
                xyz, merged = np.vstack([merge_with[0], xyz]), True
                self.journal.go(State.CHECKING, f"checking the two scans as one ({len(xyz)} points)")
            except InputError as exc:  # the vehicle moved between them: the new scan alone
                self.journal.go(State.CHECKING, f"not merged with the first scan: {exc}")
        roof_local = roof_z - self.frame.home_z_m
        low, top = roof_band_m(roof_local, sensor.sensor_xyz[2])
        # the band from the map's roof in the vehicle's own frame, which the check keeps
        filters = replace(
            self.check_params.filters,
            altitude_min_m=low,
            altitude_max_m=top,
            altitude_reference=BandReference.FRAME,
        )
        params = replace(self.check_params, filters=filters)
        prior = self.frame.to_map(np.asarray(sensor.sensor_xyz))[:2]
        report = check_landing(xyz, self.city, [zone], prior, sensor, params)
        self.last_check = (xyz, report)  # for pictures; the result keeps plain data
        check = report.as_dict()
        check["scan"] = {
            "file": str(files.cloud),
            "points": len(cloud),
            "sensor_local_m": meta["sensor_local_m"],
            "merged_with_previous": merged,
        }
        self.result.checks.append(check)
        # the result shows the check the descent rests on: the latest accepted match (an
        # inconclusive re-check lower down is in ``checks``, not here)
        accepted = report.match is not None and report.match.accepted
        if accepted or self.result.match is None or not self.result.match.get("accepted"):
            self.result.match = report.match.as_dict() if report.match is not None else None
            self.result.zone = report.zones[0].as_dict() if report.zones else None
        if report.match is None or not report.match.accepted:
            return report, None
        self.frame = FrameEstimate.from_match(report.match, self.frame.home_z_m)
        corners = report.zones[0].corners_cloud
        inside = shapely.contains_xy(shapely.Polygon(corners), xyz[:, 0], xyz[:, 1])
        z = float(np.median(xyz[inside, 2])) if inside.any() else roof_local
        centre = np.array([*corners.mean(axis=0), z])
        return report, centre

    def _scan_watch(self, state: State) -> None:
        """While a scan is taken and downloaded: the crash and link watch, and the guided
        target kept flowing (PX4 leaves OFFBOARD when setpoints stop for half a second)."""
        self.watch.state(f"{state}: waiting for the scan")
        self._hold_target()

    def _ask(self, request: ApprovalRequest) -> bool:
        box: list[bool] = []
        worker = threading.Thread(target=lambda: box.append(bool(self.approve(request))), daemon=True)
        worker.start()
        self.watch.wait(
            "waiting for approval", lambda s: not worker.is_alive(), self.params.approval_timeout_s
        )
        return bool(box and box[0])

    # --- down ------------------------------------------------------------------------------
    def _descend(
        self, rank: int, perch: Perch, zone: np.ndarray, roof_z: float, centre: np.ndarray, first_report
    ) -> None:
        p = self.params
        self._enter_guided(local_enu(self.vehicle.state))
        for h in p.recheck_heights_m:
            self.journal.go(State.DESCENDING, f"to {h:.0f} m over the zone for a re-check")
            self._goto(centre + np.array([0, 0, h]), "descending to the re-check height", p.descent_timeout_s)
            report, again = self._scan_and_check(perch, zone, roof_z, State.RECHECKING)
            if again is None:  # lower down the scan may not pin the pose: no new verdict
                self._hold_here()
                self.journal.go(
                    State.HOLD,
                    f"the re-check at {h:.0f} m could not localize ({report.reason}); asking again",
                )
                if not self._ask(ApprovalRequest(rank, perch, first_report, tuple(centre), True, 0.0)):
                    raise Cancelled("the operator did not approve after an inconclusive re-check")
                self._enter_guided(local_enu(self.vehicle.state))
                continue
            if not report.land:
                self._hold_here()
                self.journal.go(State.HOLD, f"the verdict flipped on the re-check: {report.reason}")
                raise NextPerch(f"re-check at {h:.0f} m: {report.reason}")
            moved = float(np.hypot(*(again[:2] - centre[:2])))
            if moved > p.zone_tolerance_m:
                self._hold_here()
                self.journal.go(State.HOLD, f"the zone moved {moved:.2f} m on the re-check; asking again")
                if not self._ask(ApprovalRequest(rank, perch, report, tuple(again), True, moved)):
                    raise Cancelled(f"the operator did not approve after the zone moved {moved:.2f} m")
                self._enter_guided(local_enu(self.vehicle.state))
            centre = again
        self.journal.go(State.LANDING, "final approach, then landing on the zone")
        final = centre + np.array([0, 0, p.final_height_m])
        self._goto(final, "descending to the final height", p.descent_timeout_s)
        self._goto(final, "settling over the zone", p.descent_timeout_s, tolerance_m=p.land_tolerance_m)
        self.watch.landing = True
        self.vehicle.land_local(centre[1], centre[0])
        st = self.watch.wait(
            "landing", lambda s: s.landed_state == LandedState.ON_GROUND and not s.armed, p.descent_timeout_s
        )
        landed = local_enu(st)
        self.result.landed_local_m = np.round(landed, 3).tolist()
        self.result.landed_map_m = np.round(self.frame.to_map(landed), 3).tolist()
        self._point_camera()
        self.result.outcome = Outcome.PERCHING
        self.result.reason = f"perched on perch {rank} ({perch.building_id})"
        self.journal.go(State.PERCHING, self.result.reason)

    def _point_camera(self) -> None:
        target_local = self.frame.to_local(np.asarray(self.target.centre_m, float))
        lat, lon, alt = believed_geodetic(
            target_local, self._origin, self.vehicle.state, self.frame, self.city
        )
        self.journal.go(State.POINTING, "camera to the target (ROI)")
        with contextlib.suppress(VantageError):
            self.vehicle.set_roi(float(lat), float(lon), float(alt))


class _NoPerch(VantageError):
    exit_code = ExitCode.NOT_FEASIBLE
