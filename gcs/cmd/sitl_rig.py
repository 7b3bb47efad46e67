"""``vantage sitl-rig PROCEDURE.toml``: ArduCopter SITL with the LiDAR payload riding along,
for a procedure to be flown against by hand (``vantage run`` or ``vantage tui`` in another
terminal). It prints the URL to connect to and runs until Ctrl-C; ``--record FILE`` keeps
the payload's record of SITL's truth (JSON lines) when it ends. SIGINT, SIGTERM and
SIGHUP to its PID end it as Ctrl-C does: both processes are stopped (``gcs.cmd.stop_signals``).
The rig itself is ``gcs.payload.rig``.
"""

from __future__ import annotations

import argparse
import shutil
import signal
import time

from gcs.cmd.args import number_within
from gcs.cmd.stop_signals import STOP_SIGNALS, stop_signals_as_ctrl_c
from planning.errors import ExitCode


def run(args: argparse.Namespace) -> int:
    from gcs.payload.rig import RigConfig, SitlRig

    config = RigConfig(
        speedup=args.speedup,
        drift_offset_m=(args.drift_east_m, args.drift_north_m),
        heading_error_deg=args.heading_error_deg,
    )
    print(f"starting ArduCopter SITL and the LiDAR payload for {args.procedure} ...", flush=True)
    with stop_signals_as_ctrl_c(), SitlRig.start(args.procedure, config) as rig:
        print(
            f"ready: vantage run {args.procedure} --connect {rig.url} --heartbeat-hz {config.speedup:g}\n"
            f"  (SITL instance {rig.sitl.instance}, speedup {config.speedup:g}; the LiDAR is component 101;"
            f" Ctrl-C stops both)",
            flush=True,
        )
        try:
            while True:
                rig.check_alive()
                time.sleep(0.5)
        except KeyboardInterrupt:
            for sig in STOP_SIGNALS:  # a second signal must not cut the clean-up short
                signal.signal(sig, signal.SIG_IGN)
            print("stopping SITL and the payload", flush=True)
        finally:
            if args.record:
                shutil.copyfile(rig.record_path, args.record)
                print(f"truth record: {args.record}")
    return ExitCode.OK


def add_parser(sub, help: str) -> None:
    from gcs.payload.rig import RigConfig

    d = RigConfig()
    p = sub.add_parser("sitl-rig", help=help)
    p.add_argument("procedure", help="procedure TOML: the map the payload scans and the home SITL starts at")
    p.add_argument("--speedup", type=number_within(1, 10, "x real time"), default=d.speedup)
    east, north = d.drift_offset_m
    p.add_argument(
        "--drift-east-m", type=number_within(-50, 50, "m"), default=east, help="odometry offset east"
    )
    p.add_argument("--drift-north-m", type=number_within(-50, 50, "m"), default=north, help="... and north")
    p.add_argument(
        "--heading-error-deg",
        type=number_within(-20, 20, "degrees"),
        default=d.heading_error_deg,
        help="the EKF's north, turned by a declination set this far off",
    )
    p.add_argument("--record", metavar="FILE", help="keep the payload's truth record (JSON lines) here")
    p.set_defaults(func=run)
