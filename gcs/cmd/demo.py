"""``vantage demo``: the main job on the bundled defaults (for now: a perch plan)."""

from __future__ import annotations

import argparse
from pathlib import Path

from gcs.cmd import plan_perch
from gcs.defaults import DEFAULT_MAP, DEFAULT_POI_LAT_LON_ALT


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    lat, lon, alt = DEFAULT_POI_LAT_LON_ALT
    perch_args = argparse.Namespace(
        map=str(DEFAULT_MAP),
        map_crs=None,
        poi=f"{lat},{lon},{alt}",
        poi_local=None,
        foi_local=None,
        params=None,
        json=args.json,
        png=str(out / "perch.png"),
        output=str(out / "perch.json"),
    )
    return plan_perch.run(perch_args)


def add_parser(sub) -> None:
    p = sub.add_parser("demo", help="run the main job on the bundled defaults")
    p.add_argument("--out", default="out", help="directory for pictures and JSON (default: out)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)
