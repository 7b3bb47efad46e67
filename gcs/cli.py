"""The ``vantage`` command line: one entry point, subcommands in ``gcs.cmd``.

Every error a user can cause ends as one line on stderr and a non-zero exit code, one
meaning per code (``planning.errors.ExitCode``, the README's table); never a traceback.
A bug ends as one line too, exit 1, its traceback in a crash log.
"""

from __future__ import annotations

import argparse
import os
import sys

from planning.errors import ExitCode, VantageError


def build_parser() -> argparse.ArgumentParser:
    from gcs.cmd import (
        demo,
        ftp,
        keygen,
        land_check,
        map_info,
        mission,
        param,
        plan_coverage,
        plan_perch,
        replay,
        run,
        signing,
        sim,
        sitl_rig,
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
    param.add_parser(sub)
    keygen.add_parser(sub)
    signing.add_parser(sub)
    sim.add_parser(sub)
    run.add_parser(sub)
    sitl_rig.add_parser(sub)
    replay.add_parser(sub)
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
        return ExitCode.CANCELLED
    except BrokenPipeError:
        # the reader went away (``vantage mission show | head``): nothing left to say to it
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return ExitCode.BROKEN_PIPE
    except Exception as exc:  # a bug: one line for the operator, the traceback kept for us
        log = _crash_log(exc)
        print(f"vantage: internal error: {type(exc).__name__}: {exc} (traceback in {log})", file=sys.stderr)
        return ExitCode.INTERNAL


def _crash_log(exc: BaseException) -> str:
    """The traceback of ``exc`` in a file of its own ($XDG_STATE_HOME/vantage, else the
    temporary folder); its path, or a note that it could not be written."""
    import tempfile
    import time
    import traceback
    from pathlib import Path

    text = "".join(traceback.format_exception(exc))
    stamp = time.strftime("%Y%m%d-%H%M%S")
    from gcs.state_dir import state_dir
    from planning.private_files import make_folder_private, write_private_text

    for folder, own in ((state_dir(), True), (Path(tempfile.gettempdir()), False)):
        try:
            if own:  # a crash log holds the command line and the flight's state: its owner's alone
                make_folder_private(folder)
            path = folder / f"crash-{stamp}-{os.getpid()}.log"
            write_private_text(path, f"vantage {' '.join(sys.argv[1:])}\n{text}")
            return str(path)
        except OSError:
            continue
    return "no log: the state and temporary folders are not writable"


if __name__ == "__main__":
    sys.exit(main())
