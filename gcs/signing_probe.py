"""Does signing protect this port? Ask the vehicle something harmless, unsigned, and see.

A vehicle that took a key signs its own messages, but that says nothing about what it
accepts: ArduPilot (4.0.7 SITL pinned down, and its source since) lets every unsigned or
wrongly signed message through on MAVLink channel 0, SERIAL0, which it takes for a USB
cable, and only RADIO_STATUS and RADIO through on the others. So after ``signing setup``
the same link sends one unsigned PARAM_REQUEST_READ (parameter index 0: every autopilot
has one, and reading it changes nothing). An answer means anyone who reaches this port
can command the vehicle without the key. No answer is checked against the same request
signed: if that goes unanswered too, the probe cannot tell.
"""

from __future__ import annotations

import enum
import time

from gcs.link import Link, VehicleInfo

TRIES = 3
WAIT_S = 1.0  # per try; a vehicle answers a parameter read within a round trip


class UnsignedAccess(enum.StrEnum):
    ACCEPTED = "accepted"  # an unsigned request was answered: signing protects nothing here
    REFUSED = "refused"  # ignored unsigned, answered signed: this port needs the key
    UNKNOWN = "unknown"  # neither was answered


def _answered(link: Link, target: VehicleInfo, signed: bool) -> bool:
    sub = link.subscribe({"PARAM_VALUE"})
    try:
        for _ in range(TRIES):
            msg = link.mav.param_request_read_encode(target.system_id, target.component_id, b"", 0)
            link.send(msg) if signed else link.send_unsigned(msg)
            deadline = time.monotonic() + WAIT_S
            while (left := deadline - time.monotonic()) > 0:
                reply = sub.get(left)
                if reply is not None and reply.get_srcSystem() == target.system_id and reply.param_index == 0:
                    return True
        return False
    finally:
        link.unsubscribe(sub)


def probe_unsigned_access(link: Link, target: VehicleInfo) -> UnsignedAccess:
    """What ``target`` does with an unsigned request on ``link`` (which must hold the key)."""
    if _answered(link, target, signed=False):
        return UnsignedAccess.ACCEPTED
    return UnsignedAccess.REFUSED if _answered(link, target, signed=True) else UnsignedAccess.UNKNOWN


def describe(access: UnsignedAccess, url: str) -> str:
    if access is UnsignedAccess.ACCEPTED:
        return (
            f"{url} ACCEPTS UNSIGNED COMMANDS: anyone who reaches this port can command the vehicle"
            " without the key. ArduPilot lets unsigned messages through on SERIAL0 (its USB port;"
            " TCP 5760 in SITL): fly with the radio and this GCS on SERIAL1 or above"
            " (SERIALn_PROTOCOL 2) and keep SERIAL0 to a cable (docs/signing.md)"
        )
    if access is UnsignedAccess.REFUSED:
        return (
            f"{url} refuses unsigned commands: an unsigned request went unanswered, a signed one was answered"
        )
    return (
        f"{url}: could not tell whether unsigned commands are refused (a signed request went unanswered too)"
    )
