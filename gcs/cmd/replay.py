"""``vantage replay FILE.tlog --out URL [--speed K]``: a recorded session, played back."""

from __future__ import annotations

import argparse

from gcs.cmd.args import number_within
from gcs.cmd.output import print_json


def run(args: argparse.Namespace) -> int:
    from gcs.replay import replay

    report = replay(args.tlog, args.out, args.speed)
    if args.json:
        print_json(report.__dict__)
    else:
        print(
            f"replayed {report.packets} packets ({report.recorded_s:.1f} s recorded) in"
            f" {report.seconds:.1f} s; {report.skipped} of the recording ground station's own skipped"
        )
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("replay", help="play a telemetry log (.tlog) back to a URL, e.g. for the TUI or QGC")
    p.add_argument("tlog")
    p.add_argument(
        "--out",
        default="udpout:127.0.0.1:14550",
        metavar="URL",
        help="where to play it (default: QGC's port)",
    )
    p.add_argument("--speed", type=number_within(0.01, 1000, "x"), default=1.0, help="1: as recorded")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)
