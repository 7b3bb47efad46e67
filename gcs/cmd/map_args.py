"""The map options every command that reads a map shares, and loading it with its warnings."""

from __future__ import annotations

import argparse
import sys

from planning.city.model import City


def add_map_crs_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--map-crs", help="CRS of a map file that does not declare one (e.g. EPSG:28992)")
    p.add_argument(
        "--force-map-crs",
        action="store_true",
        help="read the map in --map-crs even where the file declares another CRS",
    )


def load_map(path, args: argparse.Namespace | None = None, crs: str | None = None) -> City:
    """The city in ``path``; the loader's warnings (a --map-crs overruled) go to stderr."""
    from planning.city.load import load_city

    if args is not None:
        crs = getattr(args, "map_crs", None)
    city = load_city(path, crs=crs, force_crs=bool(getattr(args, "force_map_crs", False)))
    for warning in city.report.warnings:
        print(f"vantage: warning: {warning}", file=sys.stderr)
    return city
