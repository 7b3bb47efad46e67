"""A flight mode's name as the firmware calls it: the vocabulary of ``VehicleState.mode``.

Written out, rather than built from pymavlink's tables at import, so an editor completes
``ModeName.GUIDED`` and a typo fails at once; ``tests/gcs/test_flight_modes.py`` holds that
it lists every name of pymavlink's ArduCopter, ArduPlane and PX4 tables. It is a
``StrEnum``: ``state.mode == "GUIDED"`` still holds, and it is written to JSON as its name.
A HEARTBEAT whose mode number no table holds reads ``UNKNOWN`` (falsy), with the number in
``VehicleState.custom_mode``.
"""

from __future__ import annotations

import enum


class ModeName(enum.StrEnum):
    UNKNOWN = ""
    # ArduCopter's (pymavlink's mode_mapping_acm)
    ACRO = "ACRO"
    ALT_HOLD = "ALT_HOLD"
    AUTO = "AUTO"
    AUTOROTATE = "AUTOROTATE"
    AUTOTUNE = "AUTOTUNE"
    AUTO_RTL = "AUTO_RTL"
    AVOID_ADSB = "AVOID_ADSB"
    BRAKE = "BRAKE"
    CIRCLE = "CIRCLE"
    DRIFT = "DRIFT"
    FLIP = "FLIP"
    FLOWHOLD = "FLOWHOLD"
    FOLLOW = "FOLLOW"
    GUIDED = "GUIDED"
    GUIDED_NOGPS = "GUIDED_NOGPS"
    LAND = "LAND"
    LOITER = "LOITER"
    OF_LOITER = "OF_LOITER"
    POSHOLD = "POSHOLD"
    POSITION = "POSITION"
    RATE_ACRO = "RATE_ACRO"
    RTL = "RTL"
    SMART_RTL = "SMART_RTL"
    SPORT = "SPORT"
    STABILIZE = "STABILIZE"
    SYSTEMID = "SYSTEMID"
    THROW = "THROW"
    TURTLE = "TURTLE"
    ZIGZAG = "ZIGZAG"
    # ArduPlane's besides (mode_mapping_apm)
    AUTOLAND = "AUTOLAND"
    CRUISE = "CRUISE"
    FBWA = "FBWA"
    FBWB = "FBWB"
    INITIALISING = "INITIALISING"
    LOITERALTQLAND = "LOITERALTQLAND"
    MANUAL = "MANUAL"
    QACRO = "QACRO"
    QAUTOTUNE = "QAUTOTUNE"
    QHOVER = "QHOVER"
    QLAND = "QLAND"
    QLOITER = "QLOITER"
    QRTL = "QRTL"
    QSTABILIZE = "QSTABILIZE"
    TAKEOFF = "TAKEOFF"
    THERMAL = "THERMAL"
    TRAINING = "TRAINING"
    # PX4's besides (px4_map)
    ALTCTL = "ALTCTL"
    FOLLOWME = "FOLLOWME"
    MISSION = "MISSION"
    OFFBOARD = "OFFBOARD"
    POSCTL = "POSCTL"
    RATTITUDE = "RATTITUDE"
    RTGS = "RTGS"
    STABILIZED = "STABILIZED"

    @classmethod
    def of(cls, name: str) -> ModeName:
        """The member named ``name`` (any case); ``UNKNOWN`` for one not listed."""
        try:
            return cls(name.upper())
        except ValueError:
            return cls.UNKNOWN
