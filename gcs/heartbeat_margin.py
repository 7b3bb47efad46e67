"""Whether this GCS's heartbeat rate leaves the vehicle's GCS failsafe a safe margin.

The failsafe trips after ``timeout_s`` of the vehicle's own time without a GCS heartbeat.
A SITL sped up N times (``SIM_SPEEDUP``) counts that in simulated seconds: ArduCopter's
5 s are 1 s of real time at speedup 5, and a 1 Hz heartbeat delayed by a busy machine
tripped it six times in one session. Two missed beats must fit in half the real timeout.
"""

from __future__ import annotations

import math

from gcs.gcs_failsafe import GcsFailsafe
from gcs.params import ParamClient, ParamError

MISSED_BEATS = 2  # a late beat and a lost one
MARGIN = 0.5  # of the timeout, in real time
SPEEDUP_WAIT_S = 1.5  # a real vehicle has no SIM_SPEEDUP and does not answer for it


def sim_speedup(vehicle) -> float:
    """SITL's SIM_SPEEDUP (1 on a real vehicle, which has no such parameter)."""
    try:
        value = ParamClient(vehicle.link, vehicle.info, stall_timeout_s=SPEEDUP_WAIT_S).get("SIM_SPEEDUP")
    except ParamError:
        return 1.0
    return float(value) if value > 0 else 1.0


def heartbeat_margin_warning(failsafe: GcsFailsafe, period_s: float, speedup: float = 1.0) -> str:
    """'' where the rate is safe, else what to do about it."""
    if not failsafe.armed or not failsafe.timeout_s:
        return ""
    real_timeout_s = failsafe.timeout_s / max(speedup, 1e-6)
    if MISSED_BEATS * period_s <= MARGIN * real_timeout_s:
        return ""
    needed_hz = math.ceil(MISSED_BEATS / (MARGIN * real_timeout_s))
    sped = f" ({real_timeout_s:g} s of real time at SIM_SPEEDUP {speedup:g})" if speedup != 1 else ""
    return (
        f"GCS heartbeat every {period_s:g} s against a {failsafe.timeout_s:g} s GCS failsafe{sped}:"
        f" a busy moment trips {failsafe.action.value.upper()}; start with --heartbeat-hz {needed_hz}"
    )
