"""The telemetry-log options every command that connects to a vehicle shares."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from gcs.tlog import LOG_DIR_ENV, new_log_path
from planning.errors import InputError


def add_tlog_options(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--tlog",
        metavar="FILE",
        help="record the session here (default: a new .tlog in $" + LOG_DIR_ENV + ","
        " else ~/.local/state/vantage/tlogs)",
    )
    g.add_argument("--no-tlog", action="store_true", help="record no telemetry log")
    p.add_argument("--tlog-append", action="store_true", help="add this session to an existing --tlog FILE")


def session_tlog(args: argparse.Namespace, command: str) -> Path | None:
    """Where this session is recorded (None with --no-tlog); the path is said on stderr.
    An existing ``--tlog`` file without ``--tlog-append`` is one clear error, before
    anything connects."""
    if getattr(args, "no_tlog", False):
        return None
    path = Path(args.tlog) if getattr(args, "tlog", None) else new_log_path(command)
    if path.exists() and not getattr(args, "tlog_append", False):
        raise InputError(
            f"{path}: the telemetry log exists; give another file, or --tlog-append to add this session to it"
        )
    print(f"vantage: telemetry log {path}", file=sys.stderr)
    return path
