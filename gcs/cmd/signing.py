"""``vantage signing setup --connect URL --key FILE``: give a vehicle the signing key.

The key file is the one ``vantage keygen`` writes; afterwards pass it as ``--signing-key``
to every command that talks to that vehicle. Exit codes: 0 the vehicle signs with the
key; 2 bad input; 4 no vehicle; 9 the vehicle did not take the key.
"""

from __future__ import annotations

import argparse

from gcs.cmd.args import wait_seconds
from gcs.cmd.connection import add_target_option, chosen_vehicle
from gcs.cmd.output import print_json
from gcs.cmd.tlog_args import add_tlog_options, session_tlog
from gcs.link import Link
from gcs.signing import read_signing_key
from gcs.signing_setup import setup_signing


def run_setup(args: argparse.Namespace) -> int:
    key = read_signing_key(args.key)
    with Link.open(args.connect, tlog_path=session_tlog(args, "signing")) as link:
        target = chosen_vehicle(link, args)
        tries = setup_signing(link, target, key)
    if args.json:
        print_json({"ok": True, "system_id": target.system_id, "setup_messages": tries})
    else:
        print(
            f"vehicle {target.system_id} holds the key: its messages are signed with it "
            f"({tries} SETUP_SIGNING sent); pass --signing-key {args.key} from now on"
        )
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("signing", help="give a vehicle a MAVLink 2 signing key")
    actions = p.add_subparsers(dest="signing_command", required=True, metavar="ACTION")
    s = actions.add_parser("setup", help="send SETUP_SIGNING and check that the vehicle signs with the key")
    s.add_argument("--connect", required=True, metavar="URL")
    add_tlog_options(s)
    add_target_option(s)
    s.add_argument("--key", required=True, metavar="FILE", help="the key file `vantage keygen` wrote")
    s.add_argument(
        "--wait-s", type=wait_seconds, default=10.0, help="how long to wait for the vehicle's heartbeat"
    )
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=run_setup)
