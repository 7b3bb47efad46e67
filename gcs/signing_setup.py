"""Giving a vehicle a MAVLink 2 signing key (SETUP_SIGNING), and checking that it took it.

SETUP_SIGNING has no acknowledgement. A vehicle that took the key signs its own messages
from then on (ArduCopter 4.0.7 SITL does on every MAVLink 2 port), so the key is checked
by listening with it: a HEARTBEAT that passes pymavlink's signature check proves the
vehicle holds the same key. The message is re-sent a few times, since it may be lost.

What ArduPilot then enforces (pinned down against 4.0.7 SITL): an unsigned command is
dropped without an answer on every port but SERIAL0, which ArduPilot treats as its USB
port and lets through unsigned; so a ground station that must be refused unsigned
commands is on SERIAL1 or above, whose SERIALn_PROTOCOL must be 2 (MAVLink 2, the only
version that can carry a signature). ``gcs.signing_probe`` asks the vehicle which it is.
"""

from __future__ import annotations

import time

from gcs.link import Link, VehicleInfo
from planning.errors import ExitCode, VantageError

MAVLINK_EPOCH_UNIX_S = 1420070400  # 2015-01-01, where signing timestamps count from
TRIES = 3


class SigningSetupError(VantageError):
    exit_code = ExitCode.COMMAND_REFUSED


def signing_timestamp(now_unix_s: float | None = None) -> int:
    """Now, in the signing protocol's units: 10 microseconds since 2015-01-01."""
    return int(((time.time() if now_unix_s is None else now_unix_s) - MAVLINK_EPOCH_UNIX_S) * 1e5)


def setup_signing(link: Link, target: VehicleInfo, key: bytes, wait_s: float = 3.0) -> int:
    """Send ``key`` to ``target`` and switch ``link`` to signing with it; returns how many
    SETUP_SIGNING messages it took. ``SigningSetupError`` if the vehicle never signs."""
    sub = link.subscribe({"HEARTBEAT"})
    try:
        for attempt in range(1, TRIES + 1):
            link.send(
                link.mav.setup_signing_encode(target.system_id, target.component_id, key, signing_timestamp())
            )
            if attempt == 1:
                # from here on only messages signed with the key pass the link
                link.use_signing_key(key)
                sub.drain()
            deadline = time.monotonic() + wait_s
            while (left := deadline - time.monotonic()) > 0:
                msg = sub.get(left)
                if (
                    msg is not None
                    and msg.get_srcSystem() == target.system_id
                    and getattr(msg, "_signed", False)
                ):
                    return attempt
        raise SigningSetupError(
            f"vehicle {target.system_id} sent no signed heartbeat after {TRIES} SETUP_SIGNING messages: "
            "it did not take the key (does its firmware sign? is this port MAVLink 2?)"
        )
    finally:
        link.unsubscribe(sub)
