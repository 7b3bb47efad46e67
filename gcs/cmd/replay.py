"""``vantage replay FILE.tlog --out URL [--speed K]``: a recorded session, played back."""

from __future__ import annotations

import argparse

from gcs.cmd.args import integer_within, number_within
from gcs.cmd.output import print_json
from gcs.mavlink import GCS_SYSTEM_ID


def run(args: argparse.Namespace) -> int:
    from gcs.replay import replay

    report = replay(args.tlog, args.out, args.speed, gcs_system_id=args.gcs_system, max_gap_s=args.max_gap_s)
    if args.json:
        print_json(report.__dict__)
    else:
        print(
            f"replayed {report.packets} packets ({report.recorded_s:.1f} s recorded) in"
            f" {report.seconds:.1f} s; {report.skipped} from ground stations skipped"
            + (f"; {report.gaps_cut} silences cut to {args.max_gap_s:g} s" if report.gaps_cut else "")
        )
    return 0


def add_parser(sub, help: str) -> None:
    p = sub.add_parser("replay", help=help)
    p.add_argument("tlog")
    p.add_argument(
        "--out",
        default="udpout:127.0.0.1:14550",
        metavar="URL",
        help="where to play it (default: QGC's port; udp:HOST:PORT sends there, as MAVProxy's --out)",
    )
    p.add_argument(
        "--max-gap-s",
        type=number_within(0.01, 3600, "s"),
        help="cut every silence of the log to at most this (the time between sessions, a paused GCS)",
    )
    p.add_argument(
        "--gcs-system",
        type=integer_within(1, 255, "a system id"),
        default=GCS_SYSTEM_ID,
        help="the recording GCS's id, skipped even where it sent no heartbeat (default 255); every"
        " station whose heartbeat says GCS is skipped anyway",
    )
    p.add_argument("--speed", type=number_within(0.01, 1000, "x"), default=1.0, help="1: as recorded")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)
