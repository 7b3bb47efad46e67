"""``vantage ftp ls|get --connect URL``: files on the vehicle over MAVLink FTP."""

from __future__ import annotations

import argparse

from gcs.cmd.connection import add_connection_options, open_vehicle_link
from gcs.cmd.output import print_json
from gcs.cmd.progress import ProgressPrinter
from gcs.ftp import FtpClient
from gcs.link import Link


def _open(args) -> tuple[Link, FtpClient]:
    link, vehicle = open_vehicle_link(args, "ftp")
    return link, FtpClient(link, vehicle.system_id, vehicle.component_id)  # --target-component


def run_ls(args: argparse.Namespace) -> int:
    link, ftp = _open(args)
    with link:
        entries = ftp.list_dir(args.path)
    if args.json:
        print_json([{"name": e.name, "dir": e.is_dir, "size": e.size} for e in entries])
    else:
        for e in entries:
            print(f"{'d' if e.is_dir else '-'} {e.size if e.size >= 0 else '':>10}  {e.name}")
    return 0


def run_get(args: argparse.Namespace) -> int:
    link, ftp = _open(args)
    bar = ProgressPrinter(enabled=not args.json)
    with link:
        out = ftp.download(args.remote, args.dir, progress=lambda d, t: bar("ftp", d, t))
    if args.json:
        print_json({"remote": args.remote, "local": str(out), "bytes": out.stat().st_size})
    else:
        print(f"{args.remote} -> {out} ({out.stat().st_size} bytes, CRC32 verified)")
    return 0


def add_parser(sub, help: str) -> None:
    p = sub.add_parser("ftp", help=help)
    actions = p.add_subparsers(dest="ftp_command", required=True, metavar="ACTION")
    ls = actions.add_parser("ls", help="list a directory")
    ls.add_argument("path", nargs="?", default="/")
    get = actions.add_parser("get", help="download a file (burst read, CRC32 check)")
    get.add_argument("remote")
    get.add_argument("--dir", default=".", help="local directory (the name is made safe)")
    for q in (ls, get):
        add_connection_options(q)
        q.add_argument("--json", action="store_true")
    ls.set_defaults(func=run_ls)
    get.set_defaults(func=run_get)
