"""The simulator's parameter table: fetched whole through loss, each value honoured when
set (as ArduPilot applies them, at once), a read-only one kept and said so by the echo."""

from __future__ import annotations

import time

import pytest

from gcs.mock_links import FaultModel
from gcs.params import ParamClient, ParamError
from gcs.sim.config import SimConfig
from gcs.sim.in_process import start_simulated
from tests.gcs.sim.conftest import wait_until


def test_the_table_through_loss_and_each_value_honoured():
    with start_simulated(None, SimConfig(speedup=20.0), FaultModel(drop=0.2, seed=3)) as s:
        client = ParamClient(s.link, s.vehicle.info)
        params = client.fetch_all()
        assert set(params) >= {"SYSID_THISMAV", "RTL_ALT", "FS_GCS_ENABLE", "WPNAV_SPEED", "FENCE_TOTAL"}
        assert params["RTL_ALT"].value == 3000 and params["FS_GCS_ENABLE"].value == 0
        assert client.set("RTL_ALT", 4500) == 4500 and s.sim.modes.rtl_altitude_m == 45.0
        assert client.set("WPNAV_SPEED", 350) == 350 and s.sim.model.params.max_speed_m_s == 3.5
        with pytest.raises(ParamError, match="the vehicle keeps 1"):
            client.set("SYSID_THISMAV", 7)


def test_fs_gcs_enable_turns_the_gcs_failsafe_on():
    with start_simulated(None, SimConfig(speedup=20.0)) as s:
        assert ParamClient(s.link, s.vehicle.info).set("FS_GCS_ENABLE", 1) == 1
        v = s.vehicle
        v.set_mode("GUIDED")
        v.arm()
        v.takeoff(10.0)
        wait_until(lambda: s.sim.kin.position_m[2] > s.sim.estimate.home_m[2] + 8, 20, "the take-off")
        s.link.pause_heartbeat()
        started = time.monotonic()
        wait_until(lambda: s.sim.failsafe, 10, "the GCS failsafe")
        # FS_GCS_ENABLE 1 is RTL on ArduCopter, and so in the simulator
        assert s.sim.mode.name == "RTL" and time.monotonic() - started < 5.0  # 5 s of simulated time
