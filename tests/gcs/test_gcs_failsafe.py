"""The vehicle's own GCS failsafe, read from its parameters (ArduPilot's and PX4's names)."""

from __future__ import annotations

import pytest

from gcs.gcs_failsafe import LinkLossAction
from gcs.params import ParamClient
from gcs.sim.config import SimConfig
from gcs.sim.in_process import start_simulated


@pytest.mark.parametrize(
    ("autopilot", "failsafe_s", "action", "text"),
    [
        ("ardupilot", None, LinkLossAction.NONE, "no GCS failsafe (FS_GCS_ENABLE 0)"),
        ("ardupilot", 1.5, LinkLossAction.RTL, "RTL after 1.5 s without GCS heartbeats (FS_GCS_ENABLE 1)"),
        ("px4", 1.5, LinkLossAction.RTL, "RTL after 1.5 s without GCS heartbeats (NAV_DLL_ACT 2)"),
    ],
)
def test_the_failsafe_is_read_and_named(autopilot, failsafe_s, action, text):
    with start_simulated(None, SimConfig(autopilot=autopilot, gcs_failsafe_s=failsafe_s, speedup=10)) as s:
        failsafe = s.vehicle.gcs_failsafe()
        assert failsafe.action is action
        assert failsafe.describe().startswith(text)


def test_a_changed_setting_is_what_is_read_and_what_the_simulator_does():
    with start_simulated(None, SimConfig(autopilot="px4", gcs_failsafe_s=1.0, speedup=10)) as s:
        ParamClient(s.link, s.vehicle.info).set("NAV_DLL_ACT", 3)  # land
        assert s.vehicle.gcs_failsafe().action is LinkLossAction.LAND
        assert s.sim.link_loss_action is LinkLossAction.LAND
