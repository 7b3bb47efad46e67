"""Connection strings, read as MAVProxy reads them.

Operators bring MAVProxy's habits, so a URL means here what it means there. The one
scheme whose direction depends on the option is ``udp:``: MAVProxy's ``--master
udp:HOST:PORT`` listens (pymavlink's default), its ``--out udp:HOST:PORT`` sends. So
``UrlRole`` says which side of the conversation an option is: ``MASTER`` for the vehicle
a command connects to (``--connect``), ``OUT`` for another ground station the link is
shared with or a log is played to (``--out``), ``VEHICLE`` for the simulator's own end,
where ``udp:`` is refused as ambiguous. ``docs/urls.md`` has the table beside MAVProxy's.
"""

from __future__ import annotations

import enum

from gcs.mavlink import GCS_COMPONENT_ID, GCS_SYSTEM_ID, mavutil
from planning.errors import InputError

NETWORK_SCHEMES = ("udpin:", "udpout:", "udpbcast:", "udp:", "tcp:", "tcpin:")


class UrlRole(enum.StrEnum):
    """Which side of the conversation an option's URL is."""

    MASTER = "master"  # the vehicle this GCS talks to: MAVProxy's --master
    OUT = "out"  # another ground station, or where a log is played: MAVProxy's --out
    VEHICLE = "vehicle"  # the simulator's own end, talking to a GCS


def resolved(url: str, role: UrlRole = UrlRole.MASTER) -> str:
    """``url`` with ``udp:`` made explicit for ``role`` (``udpin:`` or ``udpout:``)."""
    if not url.startswith("udp:"):
        return url
    rest = url[len("udp:") :]
    if role is UrlRole.MASTER:
        return "udpin:" + rest
    if role is UrlRole.OUT:
        return "udpout:" + rest
    raise InputError(
        f"connection {url!r}: udp: is ambiguous here; use udpout:{rest} to send to a ground station"
        f" or udpin:{rest} to wait for one"
    )


def open_connection(
    url: str,
    system_id: int = GCS_SYSTEM_ID,
    component_id: int = GCS_COMPONENT_ID,
    role: UrlRole = UrlRole.MASTER,
):
    """A pymavlink connection for ``url`` in ``role``; one clear error, naming the URL as
    the operator wrote it, for a malformed one."""
    given, url = url, resolved(url, role)
    device, baud = url, 57600
    if url.startswith("serial:"):
        device = url[len("serial:") :]
    if not url.startswith(NETWORK_SCHEMES):
        if "," in device:
            device, baud_text = device.rsplit(",", 1)
            try:
                baud = int(baud_text)
            except ValueError:
                raise InputError(f"connection {given!r}: baud rate {baud_text!r} is not a number") from None
        if not device.startswith("/") and not device.upper().startswith("COM"):
            raise InputError(
                f"connection {given!r} not understood; use udpin:HOST:PORT, udpout:HOST:PORT, "
                "tcp:HOST:PORT, tcpin:HOST:PORT or a serial device such as /dev/ttyUSB0,57600"
            )
    else:
        hostport = url.split(":", 1)[1]
        host, _, port = hostport.rpartition(":")
        if not host or not port.isdigit():
            raise InputError(f"connection {given!r}: expected HOST:PORT after the scheme")
        if not 0 < int(port) <= 65535:
            raise InputError(f"connection {given!r}: port {port} is not within 1..65535")
    try:
        return mavutil.mavlink_connection(
            device, baud=baud, source_system=system_id, source_component=component_id, autoreconnect=True
        )
    except (OSError, ValueError) as exc:
        raise InputError(f"connection {given!r} could not be opened: {exc}") from None
    except ImportError as exc:  # pymavlink imports pyserial only for a serial device
        raise InputError(f"connection {given!r}: serial links need pyserial ({exc})") from None
