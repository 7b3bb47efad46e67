"""``vantage mission upload|download|clear|show``: mission transfer as a script would use it.

Exit codes: 0 verified success; 2 bad input; 4 no vehicle; 5 timeout; 6 rejected by the
vehicle; 7 verification failed; 130 cancelled.
"""

from __future__ import annotations

import argparse
import time

from gcs.cmd.connection import add_connection_options, open_vehicle_link
from gcs.cmd.output import print_json
from gcs.cmd.progress import ProgressPrinter
from gcs.link import Link
from gcs.mission_transfer import MissionClient
from gcs.point_protocol import inclusion_only
from gcs.transfer_errors import TransferError
from missions.autopilot import FLOWN, Autopilot
from missions.formats import read_mission_file, write_mission_file
from missions.items import Mission
from missions.mavlink_enums import FRAME_NAME, MISSION_TYPES
from planning.atomic_file import check_writable
from planning.errors import InputError, VantageError


def _connect(args) -> tuple[Link, MissionClient]:
    link, target = open_vehicle_link(args, "mission")
    return link, MissionClient(link, target, args.autopilot)


def _types(name: str) -> list[str]:
    # fence and rally before the flight plan: a fence the vehicle cannot hold is refused
    # while the vehicle still flies its old mission, not after the new one replaced it
    return ["fence", "rally", "mission"] if name == "all" else [name]


def run_upload(args: argparse.Namespace) -> int:
    missions = read_mission_file(args.file)
    kinds = [k for k in _types(args.type) if args.type != "all" or len(missions[k])]
    # --type all leaves out the empty types, so there only a file with nothing at all is empty
    empty = [k for k in kinds if not len(missions[k])] if kinds else ["mission"]
    if empty and not args.allow_empty:
        raise InputError(
            f"{args.file}: no {', '.join(empty)} items; uploading nothing would clear the vehicle's "
            f"{', '.join(empty)} (pass --allow-empty to clear it on purpose)"
        )
    if args.fence_inclusion_only and "fence" in missions:
        missions["fence"] = inclusion_only(missions["fence"])
    started = time.monotonic()
    totals = {"ok": False, "items": 0, "seconds": 0.0, "retries": 0, "error": None, "protocols": {}}
    progress = ProgressPrinter(enabled=not args.json)
    try:
        link, client = _connect(args)
        with link:
            for kind in kinds:  # nothing is sent while any part would be refused
                client.check_supported(missions[kind])
            for kind in kinds:
                try:
                    r = client.upload(
                        missions[kind],
                        verify=not args.no_verify,
                        progress=progress,
                        allow_empty=args.allow_empty,
                    )
                except TransferError as exc:
                    totals["retries"] += exc.retries
                    raise
                totals["items"] += r.items
                totals["retries"] += r.retries
                totals["protocols"][kind] = r.protocol
                totals.setdefault("verified", True)
                totals["verified"] = totals["verified"] and r.verified
                totals["rtt_ms"] = r.rtt_ms
        totals["ok"] = True
    except VantageError as exc:
        totals["error"] = str(exc)
        totals["seconds"] = round(time.monotonic() - started, 3)
        if args.json:
            print_json(totals)
            return exc.exit_code
        raise
    totals["seconds"] = round(time.monotonic() - started, 3)
    if args.json:
        print_json(totals)
    else:
        check = "verified by download" if not args.no_verify else "not verified (--no-verify)"
        legacy = [f"{k} as {p}s" for k, p in totals["protocols"].items() if p != "mission"]
        print(
            f"uploaded {totals['items']} items ({', '.join(kinds)}) in {totals['seconds']:.1f} s, "
            f"{totals['retries']} retries, {check}" + (f" ({', '.join(legacy)})" if legacy else "")
        )
    return 0


def run_download(args: argparse.Namespace) -> int:
    check_writable(args.output)  # before the vehicle is asked for anything
    link, client = _connect(args)
    progress = ProgressPrinter(enabled=not args.json)
    with link:
        missions = {k: client.download(MISSION_TYPES[k], progress=progress) for k in _types(args.type)}
    for k in MISSION_TYPES:
        missions.setdefault(k, Mission((), MISSION_TYPES[k]))
    write_mission_file(args.output, missions, firmware=client.conventions)
    n = sum(len(m) for m in missions.values())
    if args.json:
        print_json({"ok": True, "items": n, "file": args.output})
    else:
        print(f"downloaded {n} items to {args.output}")
    return 0


def run_clear(args: argparse.Namespace) -> int:
    link, client = _connect(args)
    with link:
        for k in _types(args.type):
            client.clear(MISSION_TYPES[k])
    if args.json:
        print_json({"ok": True, "cleared": _types(args.type)})
    else:
        print(f"cleared {', '.join(_types(args.type))} on the vehicle")
    return 0


def run_show(args: argparse.Namespace) -> int:
    missions = read_mission_file(args.file)
    if args.json:
        print_json({k: [vars(i) | {"name": i.name} for i in m.items] for k, m in missions.items()})
        return 0
    for kind, m in missions.items():
        if not len(m):
            continue
        home = f", home {m.home[0]:.6f}, {m.home[1]:.6f}" if m.home else ""
        print(f"{kind}: {len(m)} items{home}")
        for seq, it in enumerate(m.items):
            where = f"{it.lat_deg:.7f}, {it.lon_deg:.7f}, {it.z:.1f} m" if it.is_global else f"z {it.z:g}"
            frame = FRAME_NAME.get(it.frame, str(it.frame)).removeprefix("MAV_FRAME_")
            params = ", ".join(f"{p:g}" for p in it.params())
            print(f"  {seq:4d}  {it.name:<28} {frame:<24} [{params}]  {where}")
    return 0


def _common(p, connect: bool = True) -> None:
    if connect:
        add_connection_options(p)
        p.add_argument("--type", default="mission", choices=[*MISSION_TYPES, "all"])
        p.add_argument(
            "--autopilot", type=Autopilot, choices=FLOWN, help="force conventions (default: from HEARTBEAT)"
        )
    p.add_argument("--json", action="store_true", help="print one JSON object")


def add_parser(sub) -> None:
    p = sub.add_parser("upload", help="upload a .plan or .waypoints file, verified by download")
    p.add_argument("file")
    p.add_argument("--no-verify", action="store_true", help="trust the final ACK; skip the download check")
    p.add_argument(
        "--allow-empty",
        action="store_true",
        help="upload an empty mission, fence or rally list, which clears the vehicle's",
    )
    p.add_argument(
        "--fence-inclusion-only",
        action="store_true",
        help="upload the fence's inclusion polygon alone (all a FENCE_POINT firmware, ArduPlane 4.0, holds)",
    )
    _common(p)
    p.set_defaults(func=run_upload)
    p = sub.add_parser("download", help="download the vehicle's mission into a file")
    p.add_argument("-o", "--output", required=True, help=".plan, .waypoints, .kml or .geojson")
    _common(p)
    p.set_defaults(func=run_download)
    p = sub.add_parser("clear", help="clear the vehicle's mission")
    _common(p)
    p.set_defaults(func=run_clear)
    p = sub.add_parser("show", help="list the items of a mission file")
    p.add_argument("file")
    _common(p, connect=False)
    p.set_defaults(func=run_show)
