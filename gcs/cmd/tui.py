"""``vantage tui [--map FILE] [--connect URL | --sim]``: the operator's terminal UI."""

from __future__ import annotations

import argparse

from gcs.cmd.args import number_within
from gcs.cmd.connection import add_heartbeat_option, add_out_option, add_source_system_option
from gcs.cmd.tlog_args import add_tlog_options, session_tlog
from planning.errors import InputError

TUI_HEARTBEAT_HZ = 2.0


def run(args: argparse.Namespace) -> int:
    from gcs.signing import read_signing_key
    from gcs.tui.app import run_tui

    if sum(map(bool, (args.connect, args.sim, args.replay))) > 1:
        raise InputError("give one of --connect URL, --sim, --replay FILE")
    key = read_signing_key(args.signing_key) if args.signing_key else None
    tlog = session_tlog(args, "tui") if args.connect else None
    return run_tui(
        args.map,
        args.connect,
        args.sim,
        args.procedure,
        args.speedup,
        key,
        tlog,
        not args.no_tlog,
        args.out,
        args.replay,
        args.source_system,
        args.heartbeat_hz,
    )


def add_parser(sub, help: str) -> None:
    p = sub.add_parser("tui", help=help)
    p.add_argument("--map", help="map file (default: the procedure's, the bundled Singapore CBD)")
    p.add_argument("--connect", metavar="URL", help="a vehicle, e.g. udp:127.0.0.1:14550 (SITL)")
    p.add_argument("--sim", action="store_true", help="start a simulated GPS-denied copter in-process")
    p.add_argument("--replay", metavar="FILE.tlog", help="watch a recorded session (at --speedup)")
    p.add_argument(
        "--speedup", type=number_within(0.1, 100, "x"), default=1.0, help="the simulator's speed-up"
    )
    p.add_argument(
        "--procedure", help="perch-and-stare procedure file (default: data/procedures/parliament_house.toml)"
    )
    p.add_argument("--signing-key", metavar="FILE", help="32-byte MAVLink 2 signing key (hex, mode 0600)")
    add_source_system_option(p)
    # twice a second: a busy terminal's gap must stay far from any GCS failsafe's timeout
    add_heartbeat_option(p, default_hz=TUI_HEARTBEAT_HZ)
    add_tlog_options(p)
    add_out_option(p)
    p.set_defaults(func=run)
