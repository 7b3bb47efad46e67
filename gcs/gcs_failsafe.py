"""What the autopilot does on its own when the ground station goes silent.

When the link is lost the GCS can command nothing: the vehicle's own GCS failsafe is
what happens next, so a procedure reads it before take-off and names it in its result.
ArduCopter: ``FS_GCS_ENABLE`` (0 off, 1 RTL, 2 RTL but finish an AUTO mission, 3 SmartRTL
or RTL, 4 SmartRTL or LAND, 5 LAND), after ``FS_GCS_TIMEOUT`` seconds without a GCS
heartbeat from ArduCopter 4.1 on (ArduPilot PR 15785) and a fixed 5 s before (4.0.7 has
no such parameter, and does not answer a request for one).
PX4: ``NAV_DLL_ACT`` (0 off, 1 hold, 2 return, 3 land, 5 terminate, 6 disarm) after
``COM_DL_LOSS_T`` seconds.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from gcs.conventions import Autopilot
from gcs.firmware_support import firmware_version
from gcs.link import Link, VehicleInfo
from gcs.params import ParamClient, ParamError

ARDUPILOT_4_0_TIMEOUT_S = 5.0
FS_GCS_TIMEOUT_SINCE = (4, 1, 0)
FAILSAFE_PARAM_WAIT_S = 5.0  # a vehicle without it is not kept waiting the full 20 s
OPTIONAL_PARAM_WAIT_S = 1.5  # an absent parameter gets no answer at all from ArduPilot 4.0


class LinkLossAction(enum.StrEnum):
    NONE = "none"
    RTL = "rtl"
    LAND = "land"
    HOLD = "hold"
    CONTINUE_MISSION = "continue the mission, then rtl"
    TERMINATE = "terminate"
    DISARM = "disarm"
    UNKNOWN = "unknown"


ARDUCOPTER_ACTIONS = {
    0: LinkLossAction.NONE,
    1: LinkLossAction.RTL,
    2: LinkLossAction.CONTINUE_MISSION,
    3: LinkLossAction.RTL,  # SmartRTL, else RTL
    4: LinkLossAction.LAND,  # SmartRTL, else LAND
    5: LinkLossAction.LAND,
}
PX4_ACTIONS = {
    0: LinkLossAction.NONE,
    1: LinkLossAction.HOLD,
    2: LinkLossAction.RTL,
    3: LinkLossAction.LAND,
    5: LinkLossAction.TERMINATE,
    6: LinkLossAction.DISARM,
}


@dataclass(frozen=True)
class GcsFailsafe:
    action: LinkLossAction
    parameter: str
    value: int | None
    timeout_s: float | None

    @property
    def armed(self) -> bool:
        return self.action not in (LinkLossAction.NONE, LinkLossAction.UNKNOWN)

    def describe(self) -> str:
        setting = f"{self.parameter} {self.value}" if self.value is not None else f"{self.parameter} unread"
        if self.action is LinkLossAction.NONE:
            return f"no GCS failsafe ({setting}): a lost link leaves the vehicle in its last mode"
        if self.action is LinkLossAction.UNKNOWN:
            return f"GCS failsafe unknown ({setting})"
        after = f" after {self.timeout_s:g} s without GCS heartbeats" if self.timeout_s else ""
        return f"{self.action.value.upper()}{after} ({setting})"


def read_gcs_failsafe(link: Link, info: VehicleInfo) -> GcsFailsafe:
    """The vehicle's GCS failsafe from its parameters (``UNKNOWN`` where they cannot be read)."""
    px4 = info.autopilot_name is Autopilot.PX4
    name, table = ("NAV_DLL_ACT", PX4_ACTIONS) if px4 else ("FS_GCS_ENABLE", ARDUCOPTER_ACTIONS)
    try:
        value = int(ParamClient(link, info, stall_timeout_s=FAILSAFE_PARAM_WAIT_S).get(name))
    except ParamError:
        return GcsFailsafe(LinkLossAction.UNKNOWN, name, None, None)
    action = table.get(value, LinkLossAction.UNKNOWN)
    timeout_s = None
    if action in (LinkLossAction.NONE, LinkLossAction.UNKNOWN):
        return GcsFailsafe(action, name, value, timeout_s)
    if not px4:
        version = firmware_version(link, info)
        if version is not None and version < FS_GCS_TIMEOUT_SINCE:
            return GcsFailsafe(action, name, value, ARDUPILOT_4_0_TIMEOUT_S)
    try:
        timeout_name = "COM_DL_LOSS_T" if px4 else "FS_GCS_TIMEOUT"
        timeout_s = ParamClient(link, info, stall_timeout_s=OPTIONAL_PARAM_WAIT_S).get(timeout_name)
    except ParamError:
        timeout_s = None if px4 else ARDUPILOT_4_0_TIMEOUT_S
    return GcsFailsafe(action, name, value, timeout_s)
