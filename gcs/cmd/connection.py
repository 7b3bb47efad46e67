"""Connecting a command to its vehicle: the options every connecting command shares
(``--connect``, ``--wait-s``, ``--signing-key``, the telemetry log), and one way to open
the link and find the vehicle on it."""

from __future__ import annotations

import argparse
import dataclasses

from gcs.cmd.args import integer_within, number_within, wait_seconds
from gcs.cmd.tlog_args import add_tlog_options, session_tlog
from gcs.link import Link, VehicleInfo
from gcs.mavlink import GCS_COMPONENT_ID, GCS_SYSTEM_ID
from planning.errors import VantageError


def add_connection_options(p: argparse.ArgumentParser, wait_s: float = 10.0) -> None:
    p.add_argument(
        "--connect",
        required=True,
        metavar="URL",
        help="udp:PORT listens as MAVProxy's --master (udpin:HOST:PORT), udpout:HOST:PORT, tcp:HOST:PORT,"
        " tcpin:HOST:PORT, /dev/ttyUSB0,57600",
    )
    p.add_argument(
        "--wait-s", type=wait_seconds, default=wait_s, help="how long to wait for the vehicle's heartbeat"
    )
    add_link_options(p)
    add_target_option(p)


def add_link_options(p: argparse.ArgumentParser) -> None:
    """What every command that opens a link shares: the key, this GCS's id, the heartbeat,
    the telemetry log and the other ground stations it is shared with."""
    p.add_argument("--signing-key", metavar="FILE", help="32-byte MAVLink 2 signing key (hex, mode 0600)")
    add_source_system_option(p)
    add_heartbeat_option(p)
    add_tlog_options(p)
    add_out_option(p)


def add_source_system_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--source-system",
        type=integer_within(1, 255, "a system id"),
        default=GCS_SYSTEM_ID,
        help=f"this ground station's own system id (default {GCS_SYSTEM_ID}, as QGC's and MAVProxy's:"
        " give each GCS sharing a vehicle its own)",
    )
    p.add_argument(
        "--source-component",
        type=integer_within(1, 255, "a component id"),
        default=GCS_COMPONENT_ID,
        help=f"this ground station's component id (default {GCS_COMPONENT_ID})",
    )


def link_options(args: argparse.Namespace, command: str) -> dict:
    """``Link.open``'s keywords from the shared options (the session's tlog named on stderr)."""
    from gcs.signing import read_signing_key

    key = read_signing_key(args.signing_key) if getattr(args, "signing_key", None) else None
    return {
        "signing_key": key,
        "system_id": getattr(args, "source_system", GCS_SYSTEM_ID),
        "component_id": getattr(args, "source_component", GCS_COMPONENT_ID),
        "heartbeat_hz": getattr(args, "heartbeat_hz", 1.0),
        "tlog_path": session_tlog(args, command),
        "tlog_append": getattr(args, "tlog_append", False),
        "forward_urls": getattr(args, "out", None) or (),
    }


def add_heartbeat_option(p: argparse.ArgumentParser, default_hz: float = 1.0) -> None:
    p.add_argument(
        "--heartbeat-hz",
        type=number_within(0.2, 50.0, "Hz"),
        default=default_hz,
        help=f"GCS heartbeats per second (default {default_hz:g}; a SITL at --speedup N counts its failsafe"
        " in its own time: give N times as many)",
    )


def add_target_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--target-system",
        type=integer_within(1, 255, "a system id"),
        help="the vehicle's system id (needed where several share the link)",
    )
    p.add_argument(
        "--target-component",
        type=integer_within(1, 255, "a component id"),
        help="the component commands go to (default: the autopilot's, from its heartbeat)",
    )


def chosen_vehicle(link: Link, args: argparse.Namespace) -> VehicleInfo:
    """The vehicle ``--target-system`` names (or the only one), addressed at
    ``--target-component`` if given."""
    info = link.the_vehicle(args.wait_s, getattr(args, "target_system", None))
    component = getattr(args, "target_component", None)
    return dataclasses.replace(info, component_id=component) if component else info


def add_out_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--out",
        action="append",
        default=[],
        metavar="URL",
        help="share the link with another ground station (repeat; as MAVProxy's --out: udp:HOST:PORT sends"
        " there, as udpout:; give it its own system id)",
    )


def open_vehicle_link(args: argparse.Namespace, command: str, **overrides) -> tuple[Link, VehicleInfo]:
    """The link (recorded to the session's tlog) and the vehicle heard on it; the link is
    closed again if no vehicle answers."""
    link = Link.open(args.connect, **{**link_options(args, command), **overrides})
    try:
        return link, chosen_vehicle(link, args)
    except (VantageError, KeyboardInterrupt):
        link.close()
        raise
