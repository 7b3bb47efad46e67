"""``vantage ftp ls|get --connect URL``: files on the vehicle over MAVLink FTP."""

from __future__ import annotations

import argparse

from gcs.cmd.args import integer_within, wait_seconds
from gcs.cmd.output import print_json
from gcs.cmd.progress import ProgressPrinter
from gcs.cmd.tlog_args import add_tlog_options, session_tlog
from gcs.ftp import FtpClient
from gcs.link import Link
from planning.errors import VantageError


def _open(args) -> tuple[Link, FtpClient]:
    from gcs.signing import read_signing_key

    key = read_signing_key(args.signing_key) if args.signing_key else None
    link = Link.open(args.connect, signing_key=key, tlog_path=session_tlog(args, "ftp"))
    try:
        vehicle = link.wait_vehicle(args.wait_s)
    except VantageError:
        link.close()
        raise
    return link, FtpClient(link, vehicle.system_id, args.component)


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


def add_parser(sub) -> None:
    p = sub.add_parser("ftp", help="list and fetch files on the vehicle (MAVLink FTP)")
    actions = p.add_subparsers(dest="ftp_command", required=True, metavar="ACTION")
    ls = actions.add_parser("ls", help="list a directory")
    ls.add_argument("path", nargs="?", default="/")
    get = actions.add_parser("get", help="download a file (burst read, CRC32 check)")
    get.add_argument("remote")
    get.add_argument("--dir", default=".", help="local directory (the name is made safe)")
    for q in (ls, get):
        q.add_argument("--connect", required=True, metavar="URL")
        add_tlog_options(q)
        q.add_argument(
            "--component",
            type=integer_within(1, 255, "a component id"),
            default=1,
            help="FTP server's component id (default 1)",
        )
        q.add_argument("--wait-s", type=wait_seconds, default=10.0)
        q.add_argument("--signing-key", metavar="FILE", help="32-byte MAVLink 2 signing key (hex, mode 0600)")
        q.add_argument("--json", action="store_true")
    ls.set_defaults(func=run_ls)
    get.set_defaults(func=run_get)
