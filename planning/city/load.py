"""Load a map file of any supported format into a ``City`` (by file name)."""

from __future__ import annotations

from pathlib import Path

from planning.city.heights import HeightRules
from planning.city.model import City
from planning.errors import InputError
from planning.geo import LocalFrame

OSM_SUFFIXES = (".osm", ".osm.bz2", ".osm.gz", ".osm.pbf", ".pbf", ".osc")
GEOJSON_SUFFIXES = (".geojson", ".json")
CITYJSON_SUFFIXES = (".city.json", ".cityjson")


def load_city(
    path: str | Path,
    frame: LocalFrame | None = None,
    crs: str | None = None,
    rules: HeightRules = HeightRules(),
    force_crs: bool = False,
) -> City:
    """A ``City`` from OSM XML/PBF, GeoJSON or CityJSON; ``crs`` is for a file that declares
    none (``planning.city.crs_choice``: with ``force_crs`` it overrides a declared one)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: map file not found")
    name = path.name.lower()
    if name.endswith(OSM_SUFFIXES):
        from planning.city.osm import load_osm

        return load_osm(path, frame, rules)
    if name.endswith(CITYJSON_SUFFIXES):
        from planning.city.cityjson import load_cityjson

        return load_cityjson(path, frame, crs, rules, force_crs)
    if name.endswith(GEOJSON_SUFFIXES):
        from planning.city.geojson import load_geojson

        return load_geojson(path, frame, crs, rules, force_crs)
    raise InputError(
        f"{path}: unknown map format; expected one of "
        + ", ".join(OSM_SUFFIXES + CITYJSON_SUFFIXES + GEOJSON_SUFFIXES)
    )
