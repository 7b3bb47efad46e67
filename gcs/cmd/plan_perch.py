"""``vantage plan perch``: perch spots for a POI or an FOI on a map (thesis chapter 3)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from gcs.cmd.args import floats, points
from gcs.cmd.map_args import add_map_crs_options, load_map
from gcs.cmd.output import print_json
from gcs.defaults import DEFAULT_MAP
from gcs.json_text import dumps
from planning.atomic_file import check_writable, write_text_atomic
from planning.city.model import City
from planning.params import load_params
from planning.perch import Foi, PerchParams, Poi, plan_perch
from planning.perch.target import Target


def target_from_args(city: City, args: argparse.Namespace) -> Target:
    if args.poi is not None:
        lat, lon, alt = floats(args.poi, 3, "--poi")
        return Poi(tuple(float(v) for v in city.frame.to_local(lat, lon, alt)))
    if args.poi_local is not None:
        return Poi(floats(args.poi_local, 3, "--poi-local"))
    corners = points(args.foi_local, 4, 3, "--foi-local")
    return Foi(corners)


def run(args: argparse.Namespace) -> int:
    for path in (args.output, args.png):
        if path:
            check_writable(path)
    params = load_params(PerchParams, args.params, table="perch")
    city = load_map(args.map, args)
    target = target_from_args(city, args)
    # spatial indexes belong to loading the map, not to planning
    city.build_indexes(faces=True)
    started = time.perf_counter()
    plan = plan_perch(city, target, params)
    elapsed = time.perf_counter() - started
    result = plan.as_dict(city.frame)
    result["map"] = str(args.map)
    result["target_local_m"] = target.points_m.round(3).tolist()
    if args.output:
        write_text_atomic(args.output, dumps(result) + "\n")
    if args.png:
        from planning.perch.picture import draw_perch_plan

        draw_perch_plan(city, target, plan, args.png, camera_range_m=params.camera_range_m)
    if args.json:
        print_json(result)
        return 0
    print(
        f"{target.kind.upper()} on {Path(args.map).name}: {len(plan.perches)} perches "
        f"in {elapsed * 1000:.1f} ms"
    )
    for rank, p in enumerate(result["perches"], 1):
        corner = ", roof corner" if p["at_corner"] else ""
        x, y, _ = p["position_local_m"]
        print(
            f"  #{rank}  {p['lat']:.6f}, {p['lon']:.6f}  alt {p['alt_m']:.1f} m  "
            f"({x:.1f}, {y:.1f}) m local  {p['distance_m']:.1f} m from target  "
            f"building {p['building_id']}{corner}"
        )
    stages = ", ".join(f"{k} {v * 1000:.2f}" for k, v in plan.timing_s.items())
    print(f"  stages (ms): {stages}")
    for label, path in (("plan", args.output), ("picture", args.png)):
        if path:
            print(f"  {label}: {path}")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("perch", help="perch spots on roof edges that see a POI or an FOI")
    p.add_argument("--map", default=str(DEFAULT_MAP), help="map file (default: bundled Singapore CBD)")
    add_map_crs_options(p)
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--poi", metavar="LAT,LON,ALT_M", help="point of interest, WGS84 degrees and metres")
    group.add_argument("--poi-local", metavar="X,Y,Z", help="point of interest in local metres")
    group.add_argument(
        "--foi-local",
        metavar="X,Y,Z;X,Y,Z;X,Y,Z;X,Y,Z",
        help="face of interest, 4 corners counter-clockwise seen from the front",
    )
    p.add_argument("--params", help="TOML file with a [perch] table of parameters")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--png", help="write a picture of the plan")
    p.add_argument("-o", "--output", help="write the plan as JSON")
    p.set_defaults(func=run)
