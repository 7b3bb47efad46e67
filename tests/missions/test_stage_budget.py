"""A stage past its budget is said, on the vehicle's clock where it reports one (SITL at
5x and a real copter get the same budget), on the wall's for the GCS's own computing."""

from missions.procedures.stage_budget import BUDGETS, overtime
from missions.procedures.state import State


def test_the_landing_that_hovered_53_s_at_speedup_5_is_said():
    # the operator's report: 53 s of wall time at speed-up 5 is 265 s of the vehicle's
    late = overtime(State.LANDING, wall_s=53.0, vehicle_s=265.0)
    assert late is not None and "265 s of the vehicle's time" in late and "landing" in late
    # the demo's 8.1 s of wall time (40 s of SITL's) is within it
    assert overtime(State.LANDING, wall_s=8.1, vehicle_s=40.5) is None


def test_computing_stages_run_on_the_wall_and_the_approval_has_no_budget():
    budget = BUDGETS[State.CHECKING].expected_s
    assert overtime(State.CHECKING, wall_s=budget + 1, vehicle_s=0.0) is not None
    assert overtime(State.CHECKING, wall_s=budget - 1, vehicle_s=1e6) is None
    assert overtime(State.APPROVAL, wall_s=1e6, vehicle_s=1e6) is None


def test_without_the_vehicles_clock_the_wall_is_used():
    budget = BUDGETS[State.APPROACH].expected_s
    assert overtime(State.APPROACH, wall_s=budget + 1, vehicle_s=None) is not None
    assert overtime(State.APPROACH, wall_s=budget - 1, vehicle_s=None) is None
