"""``vantage param show|get|set|save|load --connect URL``: the vehicle's parameters.

Every value shown, saved or compared is the one the vehicle holds (its float32); a set is
done only when the vehicle echoes the new value. ``load`` checks the whole file against
the vehicle's list before it sets anything: a name the vehicle does not have refuses the
file, so no half of a configuration is applied by mistake.
"""

from __future__ import annotations

import argparse
import fnmatch

from gcs.cmd.args import number_within
from gcs.cmd.connection import add_connection_options, open_vehicle_link
from gcs.cmd.output import print_json
from gcs.cmd.progress import ProgressPrinter
from gcs.param_file import KEPT_BY_THE_VEHICLE, format_value, read_param_file, same_value, write_param_file
from gcs.params import ParamClient, ParamError, ParamValue
from planning.atomic_file import check_writable
from planning.errors import InputError


def _fetch(args, client: ParamClient) -> dict[str, ParamValue]:
    bar = ProgressPrinter(enabled=not getattr(args, "json", False))
    return client.fetch_all(progress=lambda n, total: bar("params", n, total))


def run_show(args: argparse.Namespace) -> int:
    link, vehicle = open_vehicle_link(args, "param")
    with link:
        params = _fetch(args, ParamClient(link, vehicle))
    shown = {n: p for n, p in params.items() if fnmatch.fnmatchcase(n, args.pattern.upper())}
    if args.json:
        print_json({n: (int(p.value) if p.is_integer else p.value) for n, p in shown.items()})
    else:
        for n, p in shown.items():
            print(f"{n:<16} {format_value(p)}")
        print(f"{len(shown)} of {len(params)} parameters")
    return 0


def run_get(args: argparse.Namespace) -> int:
    link, vehicle = open_vehicle_link(args, "param")
    with link:
        value = ParamClient(link, vehicle).get(args.name)
    if args.json:
        print_json({args.name.upper(): value})
    else:
        print(f"{args.name.upper()} {value:.7g}")
    return 0


def run_set(args: argparse.Namespace) -> int:
    link, vehicle = open_vehicle_link(args, "param")
    with link:
        client = ParamClient(link, vehicle)
        before = client.get(args.name)  # the name exists, and its type is known for the set
        after = client.set(args.name, args.value)
    if args.json:
        print_json({"name": args.name.upper(), "before": before, "value": after})
    else:
        print(f"{args.name.upper()} {before:.7g} -> {after:.7g} (confirmed by the vehicle)")
    return 0


def run_save(args: argparse.Namespace) -> int:
    check_writable(args.file)
    link, vehicle = open_vehicle_link(args, "param")
    with link:
        params = _fetch(args, ParamClient(link, vehicle))
    write_param_file(args.file, params)
    print(f"saved {len(params)} parameters to {args.file}")
    return 0


def run_load(args: argparse.Namespace) -> int:
    wanted = read_param_file(args.file)
    link, vehicle = open_vehicle_link(args, "param")
    with link:
        client = ParamClient(link, vehicle)
        held = _fetch(args, client)
        unknown = sorted(set(wanted) - set(held))
        if unknown:
            names = ", ".join(unknown[:5]) + (", ..." if len(unknown) > 5 else "")
            raise InputError(
                f"{args.file}: {len(unknown)} parameter(s) the vehicle does not have ({names}); nothing set"
            )
        kept = sorted(n for n in wanted if KEPT_BY_THE_VEHICLE.match(n))
        changes = {n: v for n, v in wanted.items() if n not in kept and not same_value(v, held[n].value)}
        done = 0
        for name, value in changes.items():
            try:
                client.set(name, value)
            except ParamError as exc:
                raise ParamError(f"{exc}; {done} of {len(changes)} changes were set before it") from None
            done += 1
    if args.json:
        print_json(
            {
                "file": args.file,
                "in_file": len(wanted),
                "changed": done,
                "names": sorted(changes),
                "kept_by_the_vehicle": kept,
                "retries": client.retries,
            }
        )
    else:
        print(
            f"{done} of {len(wanted)} parameters changed, each confirmed; {len(kept)} the vehicle keeps"
            " itself left alone (counters, totals); the rest already held"
        )
        for name in sorted(changes):
            print(f"  {name} {held[name].value:.7g} -> {wanted[name]:.7g}")
    return 0


def add_parser(sub, help: str) -> None:
    p = sub.add_parser("param", help=help)
    actions = p.add_subparsers(dest="param_command", required=True, metavar="ACTION")
    show = actions.add_parser("show", help="every parameter, or those matching a pattern (FS_*)")
    show.add_argument("pattern", nargs="?", default="*")
    get = actions.add_parser("get", help="one parameter")
    get.add_argument("name")
    put = actions.add_parser("set", help="set one parameter (confirmed by the vehicle's echo)")
    put.add_argument("name")
    put.add_argument("value", type=number_within(-3.4e38, 3.4e38, "(a float32)"))
    save = actions.add_parser("save", help="write every parameter to a file (NAME VALUE)")
    save.add_argument("file")
    load = actions.add_parser("load", help="set what a .parm/.param/.params file holds")
    load.add_argument("file")
    for q, fn in ((show, run_show), (get, run_get), (put, run_set), (save, run_save), (load, run_load)):
        add_connection_options(q)
        q.add_argument("--json", action="store_true", help="print one JSON object")
        q.set_defaults(func=fn)
