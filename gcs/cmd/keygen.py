"""``vantage keygen FILE``: a new MAVLink 2 signing key (32 random bytes, hex, mode 0600).

An existing file is never overwritten: a vehicle may already trust the key in it.
"""

from __future__ import annotations

import argparse

from gcs.signing import write_signing_key
from planning.errors import InputError


def run(args: argparse.Namespace) -> int:
    try:
        path = write_signing_key(args.file)
    except FileExistsError:
        raise InputError(f"{args.file}: exists; a new key would lock out vehicles that trust it") from None
    print(f"wrote a 32-byte signing key to {path} (mode 600); give the same file to the vehicle")
    return 0


def add_parser(sub, help: str) -> None:
    p = sub.add_parser("keygen", help=help)
    p.add_argument("file")
    p.set_defaults(func=run)
