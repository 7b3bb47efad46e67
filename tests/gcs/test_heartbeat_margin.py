"""The TUI's warning where the heartbeat rate would trip the vehicle's GCS failsafe."""

from __future__ import annotations

from gcs.gcs_failsafe import GcsFailsafe, LinkLossAction
from gcs.heartbeat_margin import heartbeat_margin_warning

RTL_5S = GcsFailsafe(LinkLossAction.RTL, "FS_GCS_ENABLE", 1, 5.0)


def test_sitl_at_speedup_5_with_a_2_hz_heartbeat_is_warned_with_the_rate_to_use():
    text = heartbeat_margin_warning(RTL_5S, 0.5, speedup=5.0)
    assert "1 s of real time at SIM_SPEEDUP 5" in text and "RTL" in text and "--heartbeat-hz 4" in text
    assert heartbeat_margin_warning(RTL_5S, 1 / 4, speedup=5.0) == ""


def test_a_real_vehicle_at_2_hz_has_its_margin_and_no_failsafe_is_no_warning():
    assert heartbeat_margin_warning(RTL_5S, 0.5) == ""
    assert heartbeat_margin_warning(RTL_5S, 2.0) != ""  # 0.5 Hz: two missed beats are 4 s of 5
    off = GcsFailsafe(LinkLossAction.NONE, "FS_GCS_ENABLE", 0, None)
    assert heartbeat_margin_warning(off, 10.0) == ""
