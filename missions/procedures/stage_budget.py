"""How long each stage of perch-and-stare should take, so a stage that lasts beyond it is
said, with what it waits for, instead of hovering silently (an operator watched the
landing stage hover 53 s with no word while the battery fell).

Flight stages are timed on the vehicle's own clock (ATTITUDE.time_boot_ms): SITL at 5x
and a real copter then have the same budget. The figures are about three times what
ArduCopter 4.0.7 SITL takes for the bundled procedure (``benchmarks/perch_sitl.py``: its
median wall seconds at speed-up 5, times 5, times 3; never under 10 s; a
longer flight to a farther perch may take longer, so this is a note, never an abort: the
procedure's own timeouts, ``descent_timeout_s`` and the like, are what end a stage).
Computing stages (planning, checking) are timed on the wall's clock. The approval waits
for the operator and has no budget here (``approval_timeout_s`` ends it).
"""

from __future__ import annotations

from dataclasses import dataclass

from missions.procedures.state import State


@dataclass(frozen=True)
class StageBudget:
    expected_s: float
    vehicle_clock: bool = True  # False: the wall's (the GCS computing, not the vehicle flying)


BUDGETS: dict[State, StageBudget] = {
    State.PLANNING: StageBudget(30.0, vehicle_clock=False),
    State.ORIGIN: StageBudget(30.0),
    State.UPLOADING: StageBudget(30.0, vehicle_clock=False),
    State.ARMING: StageBudget(20.0),
    State.TAKEOFF: StageBudget(30.0),
    State.APPROACH: StageBudget(120.0),
    State.SCANNING: StageBudget(40.0),
    State.TURNING: StageBudget(30.0),
    State.SECOND_LOOK: StageBudget(40.0),
    State.CHECKING: StageBudget(15.0, vehicle_clock=False),
    State.DESCENDING: StageBudget(45.0),
    State.RECHECKING: StageBudget(40.0),
    # SITL's ground is flat: its landing comes down from the roof's height to the ground
    # (40 s of its time, most at LAND_SPEED); on a real roof the last metres take seconds
    State.LANDING: StageBudget(120.0),
    State.POINTING: StageBudget(10.0),
    State.RTL: StageBudget(180.0),
}


def overtime(state: State, wall_s: float, vehicle_s: float | None) -> str | None:
    """None while ``state`` is within its budget (or has none), else what to tell the
    operator. ``vehicle_s``: the time in the stage on the vehicle's clock (None: it
    reports none, and the wall's is used)."""
    budget = BUDGETS.get(state)
    if budget is None:
        return None
    on_vehicle = budget.vehicle_clock and vehicle_s is not None
    spent = vehicle_s if on_vehicle else wall_s
    if spent <= budget.expected_s:
        return None
    clock = " of the vehicle's time" if on_vehicle else ""
    return f"{state} has taken {spent:.0f} s{clock}, more than the {budget.expected_s:.0f} s expected"
