"""``vantage map info FILE``: what the loader made of a map, and what it had to guess."""

from __future__ import annotations

import argparse

import numpy as np

from gcs.cmd.map_args import add_map_crs_options, load_map
from gcs.cmd.output import print_json
from planning.city.model import City


def map_summary(city: City) -> dict:
    r = city.report
    heights = city.top_m
    xmin, ymin, xmax, ymax = city.bounds_m
    corners = city.frame.to_geodetic(np.array([[xmin, ymin, 0.0], [xmax, ymax, 0.0]]))
    return {
        "file": r.source,
        "solids": len(city),
        "buildings": r.buildings,
        "parts": r.parts,
        "outlines_replaced_by_parts": r.outlines_replaced_by_parts,
        "features_read": r.features_read,
        "heights": {
            "from_tags": r.heights_from_tags,
            "from_levels": r.heights_from_levels,
            "default": r.heights_default,
            "min_m": float(heights.min()),
            "median_m": float(np.median(heights)),
            "p95_m": float(np.percentile(heights, 95)),
            "max_m": float(heights.max()),
        },
        "bbox_local_m": [xmin, ymin, xmax, ymax],
        "bbox_lat_lon": {
            "south": float(corners[0, 0]),
            "west": float(corners[0, 1]),
            "north": float(corners[1, 0]),
            "east": float(corners[1, 1]),
        },
        "size_m": [xmax - xmin, ymax - ymin],
        "frame": city.frame.as_dict(),
        "repaired": r.repaired,
        "dropped": dict(r.dropped),
    }


def run(args: argparse.Namespace) -> int:
    city = load_map(args.file, args)
    s = map_summary(city)
    if args.json:
        print_json(s)
        return 0
    h, bb = s["heights"], s["bbox_lat_lon"]
    print(f"{s['file']}")
    print(
        f"  solids        {s['solids']} ({s['buildings']} buildings, {s['parts']} parts; "
        f"{s['outlines_replaced_by_parts']} outlines replaced by their parts)"
    )
    print(
        f"  heights       {h['from_tags']} from height tags, {h['from_levels']} from levels, "
        f"{h['default']} defaulted"
    )
    print(
        f"                min {h['min_m']:.1f} m, median {h['median_m']:.1f} m, "
        f"p95 {h['p95_m']:.1f} m, max {h['max_m']:.1f} m"
    )
    print(
        f"  extent        {s['size_m'][0]:.0f} m x {s['size_m'][1]:.0f} m; "
        f"lat {bb['south']:.5f}..{bb['north']:.5f}, lon {bb['west']:.5f}..{bb['east']:.5f}"
    )
    print(f"  frame origin  {s['frame']['origin_lat_deg']:.6f}, {s['frame']['origin_lon_deg']:.6f}")
    dropped = ", ".join(f"{n} {why}" for why, n in s["dropped"].items()) or "none"
    print(f"  repaired      {s['repaired']} polygons; dropped: {dropped}")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("info", help="summarize a map file (OSM XML/PBF, GeoJSON)")
    p.add_argument("file")
    add_map_crs_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)
