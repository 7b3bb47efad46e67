"""The fleet sized for a revisit period: the fewest UAVs whose every loop is flown within
it (the one below tried and short of it), or one line saying the fleet is too small."""

from __future__ import annotations

import json
from types import SimpleNamespace

import pytest

from gcs.cli import main
from planning.coverage.fleet_size import size_fleet
from planning.coverage.plan import CoveragePlan, UavPlan
from planning.errors import NoSolutionError
from tests.conftest import DATA

AIRSPEED = 10.0


def _fleet(lengths_by_n: dict[int, list[float]]):
    """``fly(n)`` returning a plan whose loops have the given lengths, and the calls made."""
    calls = []

    def fly(n: int):
        calls.append(n)
        uavs = [UavPlan([], SimpleNamespace(length_m=m)) for m in lengths_by_n[n]]
        return CoveragePlan(None, uavs, None, None, {}, {}, airspeed_m_s=AIRSPEED)

    return fly, calls


def test_the_fewest_uavs_that_meet_the_period_and_the_one_below_tried():
    # total 3000 m at 10 m/s against 120 s: at least 3; 3 misses (a long loop), 4 meets
    lengths = {1: [3000], 3: [1300, 900, 800], 4: [1000, 800, 700, 600], 2: [1600, 1500]}
    fly, calls = _fleet(lengths)
    plan, tried = size_fleet(fly, 120.0, views=50)
    assert len(plan.uavs) == 4 and calls == [1, 3, 4]
    assert [t.uavs for t in tried] == [1, 3, 4] and tried[-1].revisit_s == 100.0


def test_a_smaller_fleet_that_also_meets_it_is_kept():
    lengths = {1: [3000], 3: [1100, 1000, 900], 2: [1150, 1100]}  # the guess 3 meets; so does 2
    fly, calls = _fleet(lengths)
    plan, _ = size_fleet(fly, 120.0, views=50)
    assert len(plan.uavs) == 2 and calls == [1, 3, 2]


def test_a_fleet_too_small_is_said_with_what_it_achieves():
    lengths = {n: [2000.0 / n + 500] * n for n in range(1, 6)}  # never under 500 m: 50 s
    fly, _ = _fleet(lengths)
    with pytest.raises(NoSolutionError, match=r"the fleet is too small: 5 UAVs fly loops of up to 90 s"):
        size_fleet(fly, 40.0, views=5)


def test_vantage_plan_coverage_sizes_the_fleet_and_reports_each_period(capsys):
    scenario = str(DATA / "scenarios" / "thesis_20m.toml")
    code = main(["plan", "coverage", "--scenario", scenario, "--revisit-s", "16", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["revisit_goal_s"] == 16 and d["uav_count"] == len(d["uavs"]) >= 2
    periods = [u["period_s"] for u in d["uavs"]]
    assert max(periods) <= 16 and d["revisit_s"] == max(periods)
    assert "1: " in d["notes"]["fleet"]  # one UAV was tried, and was too slow
    assert d["coverage_fraction"] >= 0.97


def test_uavs_and_revisit_together_are_refused_in_a_line(capsys):
    scenario = str(DATA / "scenarios" / "thesis_20m.toml")
    assert main(["plan", "coverage", "--scenario", scenario, "--uavs", "2", "--revisit-s", "900"]) == 2
    assert capsys.readouterr().err.strip().endswith("not both")
