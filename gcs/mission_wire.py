"""MissionItem <-> MISSION_ITEM_INT (and legacy MISSION_ITEM), for both ends of the protocol."""

from __future__ import annotations

from missions.items import MissionItem, deg_e7
from missions.mavlink_enums import GLOBAL_FRAMES


def item_message(
    mav, target_system: int, target_component: int, seq: int, item: MissionItem, mission_type: int
):
    """The MISSION_ITEM_INT that carries ``item`` as ``seq``."""
    return mav.mission_item_int_encode(
        target_system,
        target_component,
        seq,
        item.frame,
        item.command,
        0,
        int(item.autocontinue),
        item.param1,
        item.param2,
        item.param3,
        item.param4,
        item.x,
        item.y,
        item.z,
        mission_type,
    )


def item_from_message(msg) -> MissionItem:
    """The item a MISSION_ITEM_INT or a legacy MISSION_ITEM (float lat/lon) carries."""
    if msg.get_type() == "MISSION_ITEM" and msg.frame in GLOBAL_FRAMES:
        x, y = deg_e7(msg.x), deg_e7(msg.y)
    else:
        x, y = int(msg.x), int(msg.y)
    return MissionItem(
        msg.command,
        msg.frame,
        msg.param1,
        msg.param2,
        msg.param3,
        msg.param4,
        x,
        y,
        msg.z,
        bool(msg.autocontinue),
    )
