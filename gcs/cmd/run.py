"""``vantage run PROCEDURE.toml --connect URL``: fly perch-and-stare, headless.

Transitions print as they happen. Before the descent it asks on the terminal (``--yes``
approves in advance; without a terminal and without ``--yes`` nothing descends).
``--json`` prints the state log and the result, with the landed position in the map
frame, as one object at the end.
"""

from __future__ import annotations

import argparse
import sys

from gcs.cmd.args import wait_seconds
from gcs.cmd.connection import add_link_options, add_target_option, link_options
from gcs.cmd.map_args import load_map
from gcs.cmd.output import print_json
from gcs.cmd.stop_signals import stop_signals_as_ctrl_c
from gcs.procedure_record import write_procedure_record
from missions.procedures.perch_and_stare import ApprovalRequest
from planning.atomic_file import writable_folder


def terminal_approval(request: ApprovalRequest) -> bool:
    """Ask the operator; anything but y/yes is a no, and so is having no terminal."""
    m, z = request.report.match, request.report.zones[0]
    lines = [
        f"perch {request.perch_rank} on {request.perch.building_id}: zone {z.reason}",
        f"  match r_pa {m.r_pa:.0%}, r_fspd {m.r_fspd:.0%}, yaw {m.yaw_deg:.1f} deg; "
        f"zone inclination {z.inclination_deg:.1f} deg, roughness {z.roughness_mm:.0f} mm",
    ]
    if request.again:
        lines.append(f"  the re-check moved the zone {request.moved_m:.2f} m")
    print("\n".join(lines), file=sys.stderr)
    if not sys.stdin.isatty():
        print("  no terminal to ask on and no --yes: not descending", file=sys.stderr)
        return False
    answer = input("  descend onto the zone? [y/N] ").strip().lower()
    return answer in ("y", "yes")


def print_transition(t) -> None:
    print(f"  {t.t_s:7.1f} s  {t.state:<11} {t.reason}", flush=True)


def run(args: argparse.Namespace) -> int:
    from gcs.vehicle import Vehicle
    from missions.procedures.procedure_file import load_procedure

    spec = load_procedure(args.procedure)
    city = load_map(spec.map_path, crs=spec.map_crs)
    target = spec.target(city)
    home = spec.home_map_m(city)
    # a flight whose log cannot be written is not started
    out_dir = writable_folder(args.out_dir, private=True)
    options = link_options(args, "run")
    tlog = options["tlog_path"]
    options["source_system"] = options.pop("system_id")  # Vehicle.connect's system_id is the vehicle's
    with (
        Vehicle.connect(args.connect, wait_s=args.wait_s, system_id=args.target_system, **options) as vehicle,
        stop_signals_as_ctrl_c(),
    ):
        proc = spec.build(
            vehicle,
            city,
            out_dir / "scans",
            (lambda _r: True) if args.yes else terminal_approval,
            target=target,
            home_map_m=home,
            on_transition=None if args.json else print_transition,
        )
        result = proc.run()
    files = write_procedure_record(out_dir, proc, result, city, tlog)
    if args.json:
        print_json({**result.as_dict(), "files": files})
    else:
        print(f"{result.outcome.upper()}: {result.reason}")
        if result.landed_map_m is not None:
            x, y, z = result.landed_map_m
            print(f"  landed at ({x:.2f}, {y:.2f}, {z:.2f}) m in the map frame (through the match)")
        print("  files: " + ", ".join(files.values()))
    return result.outcome.exit_code


def add_parser(sub, help: str) -> None:
    p = sub.add_parser("run", help=help)
    p.add_argument("procedure", help="procedure TOML (see data/procedures/)")
    p.add_argument("--connect", default="udp:127.0.0.1:14550", help="the vehicle (default: SITL's port)")
    p.add_argument("--yes", action="store_true", help="approve the descent in advance")
    p.add_argument("--json", action="store_true", help="print the log and the result as JSON")
    p.add_argument(
        "--out-dir", default="out/run", help="scans, pictures and the result JSON (default: out/run)"
    )
    p.add_argument("--wait-s", type=wait_seconds, default=15.0, help="how long to wait for the vehicle")
    add_link_options(p)
    add_target_option(p)
    p.set_defaults(func=run)
