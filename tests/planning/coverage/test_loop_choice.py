"""The loop a UAV flies: coverage weighed against length (``loop_choice``)."""

from __future__ import annotations

import pytest

from gcs.cmd.plan_coverage import coverage_params
from planning.coverage.loop_choice import choose_loop, loop_worth
from planning.coverage.params import CoverageParams
from planning.errors import InputError


def test_a_much_longer_loop_for_half_a_percent_is_not_flown():
    # Moscow's tiled plan: a spline through every vantage point, 36 km, imaged 0.5 % more
    imaged, lengths = [38_367, 38_560], [6_765.0, 36_331.0]
    assert choose_loop(imaged, lengths, doubling_gain_pct=0.5) == 0
    # the old rule (the best coverage within half a percent, then the shortest) flew it
    assert choose_loop(imaged, lengths, doubling_gain_pct=0.0) == 1


def test_a_longer_loop_that_pays_for_its_length_is_flown():
    # Moscow's one-process plan: 6,743 m imaging 0.73 % more than 2,953 m (ratio 2.28)
    imaged, lengths = [38_088, 38_367], [2_953.0, 6_743.0]
    assert choose_loop(imaged, lengths, doubling_gain_pct=0.5) == 1
    assert choose_loop(imaged, lengths, doubling_gain_pct=1.0) == 0


def test_worth_is_the_same_at_every_scale():
    a = loop_worth([990, 1000], [1_000.0, 2_000.0], 0.5)
    b = loop_worth([990, 1000], [10_000.0, 20_000.0], 0.5)
    assert a == pytest.approx(b)
    assert a[1] - a[0] == pytest.approx(1.0 - 0.5)


def test_ties_go_to_the_shorter_loop():
    assert choose_loop([500, 500], [900.0, 800.0], doubling_gain_pct=0.0) == 1


def test_with_hazards_the_safest_of_the_nearly_as_good():
    imaged, lengths = [1000, 998, 900], [1_000.0, 1_050.0, 1_000.0]
    # loop 1 is within the slack of loop 0 and safer; loop 2 is safest but images 10 % less
    assert choose_loop(imaged, lengths, 0.5, hazard_rank=[3.0, 2.0, 1.0]) == 1


def test_the_trade_is_a_parameter(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("[coverage]\nloop_doubling_gain_pct = 2.5\n")
    assert coverage_params(f, None).loop_doubling_gain_pct == 2.5
    assert CoverageParams().loop_doubling_gain_pct == 0.5
    f.write_text("[coverage]\nloop_doubling_gain_pct = -1\n")
    with pytest.raises(InputError, match="loop_doubling_gain_pct"):
        coverage_params(f, None)
