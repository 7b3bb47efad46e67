"""The ``vantage`` command line: one entry point, subcommands in ``gcs.cmd``.

Every error a user can cause ends as one line on stderr and a non-zero exit code, one
meaning per code (``planning.errors.ExitCode``, docs/exit-codes.md); never a traceback.
A bug ends as one line too, exit 1, its traceback in a crash log.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from dataclasses import dataclass

from planning.errors import ExitCode, VantageError


@dataclass(frozen=True)
class Command:
    """One command of ``vantage``: its one-line help (written here alone) and the modules
    whose ``add_parser`` define it. A group (``map``, ``plan``, ``mission``) holds
    actions of its own, each module adding its ``add_parser(sub)``; any other command's
    module gets ``add_parser(sub, help)``."""

    name: str
    help: str
    modules: tuple[str, ...]
    group: str | None = None  # the group's action's dest
    metavar: str = "ACTION"


COMMANDS = (
    Command("map", "inspect map files", ("map_info",), "map_command"),
    Command("plan", "plan perch-and-stare or coverage missions", ("plan_perch", "plan_coverage"),
            "plan_command", "PLANNER"),
    Command("mission", "upload, download, clear and show missions", ("mission",), "mission_command"),
    Command("land-check", "localize the landing zone in a LiDAR scan and vet it", ("land_check",)),
    Command("ftp", "list and fetch files on the vehicle (MAVLink FTP)", ("ftp",)),
    Command("param", "show, get, set, save and load the vehicle's parameters", ("param",)),
    Command("keygen", "write a new MAVLink 2 signing key (mode 0600)", ("keygen",)),
    Command("signing", "give a vehicle a MAVLink 2 signing key", ("signing",)),
    Command("sim", "run a simulated copter or plane (ArduPilot or PX4 conventions)", ("sim",)),
    Command("run", "fly a perch-and-stare procedure file (headless)", ("run",)),
    Command("sitl-rig", "ArduCopter SITL with the LiDAR payload, for a procedure (Ctrl-C ends)",
            ("sitl_rig",)),
    Command("replay", "play a telemetry log (.tlog) back to a URL, e.g. for the TUI or QGC", ("replay",)),
    Command("tui", "the operator's terminal UI (Textual)", ("tui",)),
    Command("demo", "run the main job on the bundled defaults (simulated vehicles)", ("demo",)),
)  # fmt: skip
EVERY_COMMAND = "*"


def build_parser(selected: str | None = EVERY_COMMAND) -> argparse.ArgumentParser:
    """The parser, with only the ``selected`` command's options defined (None: none, for
    ``vantage --help``; ``EVERY_COMMAND``: all). A command's module imports what it runs
    on (pymavlink, Open3D, OR-Tools, Textual), so the others are not imported: ``vantage
    --help`` starts in a tenth of a second instead of seconds."""
    parser = argparse.ArgumentParser(
        prog="vantage", description="Vantage ground station for urban surveillance UAVs"
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for c in COMMANDS:
        if selected not in (EVERY_COMMAND, c.name):
            sub.add_parser(c.name, help=c.help)
            continue
        modules = [importlib.import_module(f"gcs.cmd.{m}") for m in c.modules]
        if c.group is None:
            modules[0].add_parser(sub, c.help)
            continue
        group = sub.add_parser(c.name, help=c.help)
        actions = group.add_subparsers(dest=c.group, required=True, metavar=c.metavar)
        for module in modules:
            module.add_parser(actions)
    return parser


def selected_command(argv: list[str]) -> str | None:
    """The command ``argv`` names (its first word; the top level has only -h before it)."""
    names = {c.name for c in COMMANDS}
    first = next((a for a in argv if not a.startswith("-")), None)
    return first if first in names else None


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
    argv = _join_negative_values(list(sys.argv[1:] if argv is None else argv))
    args = build_parser(selected_command(argv)).parse_args(argv)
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
