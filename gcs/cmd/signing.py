"""``vantage signing setup --connect URL --key FILE``: give a vehicle the signing key.

The key file is the one ``vantage keygen`` writes; afterwards pass it as ``--signing-key``
to every command that talks to that vehicle. Then the port is probed (``gcs.signing_probe``):
whether the vehicle still answers an unsigned request there is said plainly, since
signing that the port does not enforce protects nothing. The session's tlog records the
SETUP_SIGNING with its key zeroed (``gcs.tlog``). Exit codes: 0 the vehicle signs with the
key; 2 bad input; 4 no vehicle; 9 the vehicle did not take the key.
"""

from __future__ import annotations

import argparse
import sys

from gcs.cmd.args import wait_seconds
from gcs.cmd.connection import add_source_system_option, add_target_option, chosen_vehicle
from gcs.cmd.output import print_json
from gcs.cmd.tlog_args import add_tlog_options, session_tlog
from gcs.link import Link
from gcs.signing import read_signing_key
from gcs.signing_probe import UnsignedAccess, describe, probe_unsigned_access
from gcs.signing_setup import setup_signing


def run_setup(args: argparse.Namespace) -> int:
    key = read_signing_key(args.key)
    tlog = session_tlog(args, "signing")
    with Link.open(
        args.connect,
        system_id=args.source_system,
        component_id=args.source_component,
        tlog_path=tlog,
        tlog_append=args.tlog_append,
    ) as link:
        target = chosen_vehicle(link, args)
        tries = setup_signing(link, target, key)
        access = probe_unsigned_access(link, target)
    if access is UnsignedAccess.ACCEPTED:
        print(f"vantage: warning: {describe(access, args.connect)}", file=sys.stderr)
    if args.json:
        print_json(
            {"ok": True, "system_id": target.system_id, "setup_messages": tries, "unsigned_commands": access}
        )
    else:
        print(
            f"vehicle {target.system_id} holds the key: its messages are signed with it "
            f"({tries} SETUP_SIGNING sent); pass --signing-key {args.key} from now on"
        )
        if access is not UnsignedAccess.ACCEPTED:
            print(describe(access, args.connect))
    return 0


def add_parser(sub, help: str) -> None:
    p = sub.add_parser("signing", help=help)
    actions = p.add_subparsers(dest="signing_command", required=True, metavar="ACTION")
    s = actions.add_parser("setup", help="send SETUP_SIGNING and check that the vehicle signs with the key")
    s.add_argument("--connect", required=True, metavar="URL")
    add_source_system_option(s)
    add_tlog_options(s)
    add_target_option(s)
    s.add_argument("--key", required=True, metavar="FILE", help="the key file `vantage keygen` wrote")
    s.add_argument(
        "--wait-s", type=wait_seconds, default=10.0, help="how long to wait for the vehicle's heartbeat"
    )
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=run_setup)
