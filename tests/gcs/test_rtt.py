"""The retransmission timeout follows the measured link (RFC 6298's estimator, Karn's rule)."""

from __future__ import annotations

import pytest

from gcs.rtt import RttEstimator


def test_unmeasured_the_spec_value_holds_and_backs_off_on_losses():
    rtt = RttEstimator(initial_s=1.5, ceiling_s=5.0)
    assert rtt.timeout_s == 1.5 and rtt.timeout_for(0.4, 2.0) == 0.4
    for _ in range(3):
        rtt.on_timeout()
    assert rtt.timeout_s == pytest.approx(1.5 * 1.25**3)
    for _ in range(20):  # a dead link: the back-off is capped, then the ceiling holds
        rtt.on_timeout()
    assert rtt.backoff == 6.0 and rtt.timeout_s == 5.0 and rtt.timeout_for(0.4, 2.0) == 2.0


def test_a_40_ms_link_gets_a_timeout_of_a_few_round_trips_not_the_spec_value():
    rtt = RttEstimator(initial_s=1.5, ceiling_s=5.0)
    for r in [0.040, 0.042, 0.038, 0.041, 0.039] * 8:
        rtt.sample(r)
    assert rtt.srtt_s == pytest.approx(0.040, abs=0.002)
    assert 0.045 < rtt.timeout_s < 0.1  # srtt + 4 deviations + the peer's allowance
    assert rtt.timeout_for(0.4, 2.0) == rtt.timeout_s and rtt.samples == 40


def test_a_measured_link_backs_off_mildly_and_a_sample_resets_it():
    rtt = RttEstimator(initial_s=1.5, ceiling_s=5.0)
    rtt.sample(0.1)
    before = rtt.timeout_s
    for _ in range(10):
        rtt.on_timeout()
    assert rtt.backoff == 2.0 and rtt.timeout_s == pytest.approx(2 * before)
    rtt.sample(0.1)
    assert rtt.backoff == 1.0 and rtt.timeout_s < before


def test_floor_ceiling_and_nonsense_samples():
    rtt = RttEstimator(initial_s=1.0, ceiling_s=0.5, floor_s=0.05)
    assert rtt.timeout_s == 0.5  # the ceiling caps even the spec value
    rtt.sample(0.0)
    rtt.sample(-1.0)  # a clock step: no sample
    assert rtt.samples == 0 and rtt.srtt_s is None
    for _ in range(50):
        rtt.sample(0.001)
    assert rtt.timeout_s == 0.05  # a loopback link still waits the floor
    rtt.sample(3.0)  # one slow reply raises the deviation at once
    assert rtt.timeout_s == 0.5
