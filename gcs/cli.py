"""The ``vantage`` command line: one entry point, subcommands in ``gcs.cmd``.

Every error a user can cause ends as one line on stderr and a non-zero exit code
(2 bad input, 3 no solution, 4 no vehicle, 5 timeout, 6 rejected by the vehicle,
7 verification failed, 130 cancelled, 1 other); never a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys

from planning.errors import VantageError


def build_parser() -> argparse.ArgumentParser:
    from gcs.cmd import (
        demo,
        ftp,
        keygen,
        land_check,
        map_info,
        mission,
        plan_coverage,
        plan_perch,
        run,
        signing,
        sim,
        tui,
    )

    parser = argparse.ArgumentParser(
        prog="vantage", description="Vantage ground station for urban surveillance UAVs"
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    map_parser = sub.add_parser("map", help="inspect map files")
    map_info.add_parser(map_parser.add_subparsers(dest="map_command", required=True, metavar="ACTION"))
    plan_parser = sub.add_parser("plan", help="plan perch-and-stare or coverage missions")
    planners = plan_parser.add_subparsers(dest="plan_command", required=True, metavar="PLANNER")
    plan_perch.add_parser(planners)
    plan_coverage.add_parser(planners)
    mission_parser = sub.add_parser("mission", help="upload, download, clear and show missions")
    mission.add_parser(mission_parser.add_subparsers(dest="mission_command", required=True, metavar="ACTION"))
    land_check.add_parser(sub)
    ftp.add_parser(sub)
    keygen.add_parser(sub)
    signing.add_parser(sub)
    sim.add_parser(sub)
    run.add_parser(sub)
    tui.add_parser(sub)
    demo.add_parser(sub)
    return parser


# flags whose values often start with "-" (negative local coordinates), which argparse
# would otherwise take for another flag
VALUE_FLAGS = ("--poi", "--poi-local", "--foi-local", "--prior", "--zone", "--home")


def _join_negative_values(argv: list[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in VALUE_FLAGS and i + 1 < len(argv) and argv[i + 1].startswith("-"):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(_join_negative_values(list(sys.argv[1:] if argv is None else argv)))
    try:
        return int(args.func(args) or 0)
    except VantageError as exc:
        print(f"vantage: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("vantage: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (``vantage mission show | head``): nothing left to say to it
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
