"""How many UAVs a revisit period needs: the operator's first question ("how many aircraft
to watch this every 15 minutes?"), answered from the vantage set the plan already has.

A loop's period is its length over the cruise airspeed; the revisit a fleet achieves is
its longest loop's (``CoveragePlan.revisit_s``). The vantage set (stages I and II) does
not depend on the number of UAVs, only the tours and loops do, so the fleet is sized by
flying the same set with one UAV, then with as many as that plan's total length over one
period (a first guess: the loops' lengths do not fall steadily with their number, the
tours being a search), one more each time until every loop is within the period; then one
fewer, while that meets it too. So the fleet returned meets the period and the one below
it was tried and does not. A fleet that cannot meet it within ``max_uavs`` is said so,
with what it achieves.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from planning.coverage.plan import CoveragePlan
from planning.errors import NoSolutionError

MAX_UAVS = 20  # as many as --uavs takes


@dataclass(frozen=True)
class FleetTry:
    uavs: int
    revisit_s: float  # the longest loop's period
    total_m: float

    @classmethod
    def of(cls, plan: CoveragePlan) -> FleetTry:
        return cls(len(plan.uavs), plan.revisit_s, sum(u.length_m for u in plan.uavs))

    def describe(self) -> str:
        return f"{self.uavs}: {self.revisit_s:.0f} s"


def size_fleet(
    fly: Callable[[int], CoveragePlan], revisit_s: float, views: int, max_uavs: int = MAX_UAVS
) -> tuple[CoveragePlan, list[FleetTry]]:
    """The plan with the fewest UAVs whose every loop's period is at most ``revisit_s``,
    and each fleet tried; ``fly(n)`` plans the vantage set for ``n`` UAVs."""
    if not revisit_s > 0:
        raise NoSolutionError(f"a revisit period must be positive, not {revisit_s:g} s")
    tried: list[FleetTry] = []
    n, ceiling = 1, min(max_uavs, max(1, views))
    while True:
        plan = fly(n)
        tried.append(FleetTry.of(plan))
        if plan.revisit_s <= revisit_s:  # a loop out of its limits is the plan's to report
            return _fewer_while_met(fly, plan, tried, revisit_s)
        if n >= ceiling:
            said = ", ".join(t.describe() for t in tried)
            raise NoSolutionError(
                f"the fleet is too small: {n} UAVs fly loops of up to {plan.revisit_s:.0f} s at "
                f"{plan.airspeed_m_s:g} m/s, over the revisit of {revisit_s:g} s (tried {said})"
            )
        at_least = math.ceil(tried[-1].total_m / (plan.airspeed_m_s * revisit_s))
        n = min(ceiling, max(n + 1, at_least))


def _fewer_while_met(fly, plan: CoveragePlan, tried: list[FleetTry], revisit_s: float):
    while len(plan.uavs) > 1 and len(plan.uavs) - 1 not in {t.uavs for t in tried}:
        fewer = fly(len(plan.uavs) - 1)
        tried.append(FleetTry.of(fewer))
        if fewer.revisit_s > revisit_s:
            break
        plan = fewer
    return plan, tried
