"""The mode vocabulary: every name of pymavlink's tables is a ``ModeName``, and each mode
folds into a ``Behaviour``."""

from __future__ import annotations

import pytest

from gcs import flight_modes
from gcs.mavlink import mavlink, mavutil
from gcs.mode_name import ModeName
from missions.autopilot import Autopilot
from missions.behaviour import Behaviour


def test_every_mode_pymavlink_knows_is_a_member():
    names = {*mavutil.mode_mapping_acm.values(), *mavutil.mode_mapping_apm.values(), *mavutil.px4_map}
    missing = sorted(n for n in names if ModeName.of(n) is ModeName.UNKNOWN)
    assert not missing, f"add to gcs/mode_name.py: {missing}"
    assert ModeName.of("guided") is ModeName.GUIDED and ModeName.of("NO_SUCH") is ModeName.UNKNOWN


@pytest.mark.parametrize(
    ("autopilot", "mav_type", "behaviour", "name"),
    [
        (Autopilot.ARDUPILOT, mavlink.MAV_TYPE_QUADROTOR, Behaviour.HOLD, "BRAKE"),
        (Autopilot.ARDUPILOT, mavlink.MAV_TYPE_FIXED_WING, Behaviour.HOLD, "LOITER"),
        (Autopilot.PX4, mavlink.MAV_TYPE_QUADROTOR, Behaviour.GUIDED, "OFFBOARD"),
        (Autopilot.PX4, mavlink.MAV_TYPE_QUADROTOR, "land", "LAND"),  # a plain string still reads
    ],
)
def test_a_behaviour_names_the_firmwares_mode(autopilot, mav_type, behaviour, name):
    assert flight_modes.standard_mode_name(autopilot, mav_type, behaviour) == name
    mode = flight_modes.mode_named(autopilot, mav_type, name)
    assert isinstance(mode.behaviour, Behaviour) and mode.behaviour == behaviour
