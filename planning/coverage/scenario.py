"""Coverage scenarios: the thesis's synthetic cities in TOML, or an OSM map with an area.

[city]
crs = "local"                     # metres east/north of origin_lat_lon
origin_lat_lon = [1.2841, 103.8515]
[[city.building]]
shape = "cuboid"                  # cuboid | cylinder | dome | prism
center_m = [x, y]
size_m = [dx, dy]                 # cylinder/dome: [diameter]; prism: [circumradius]
height_m = 8.0
yaw_deg = 0.0                     # optional
sides = 6                         # prism only
[terrain]                         # optional DEM
grid = "file.npy"                 # heights_m[row, col], row = +y
cell_m = 2.0
origin_m = [x0, y0]
[[hazard]]
position_m = [x, y, z]
[area]
bounds_m = [xmin, ymin, xmax, ymax]
[sampling]
interval_m = 0.67
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import shapely

from planning.city.model import City, Hazard, LoadReport, Terrain
from planning.coverage.shapes import shape_buildings
from planning.errors import InputError
from planning.geo import LocalFrame
from planning.params import read_toml

DEFAULT_ORIGIN = (1.2841, 103.8515)  # Raffles Place, as the bundled defaults


@dataclass(frozen=True)
class Scenario:
    city: City
    area: shapely.Polygon  # what must be covered, local metres
    interval_m: float
    name: str = ""

    @property
    def hazards(self) -> tuple[Hazard, ...]:
        return self.city.hazards


SCHEMA = {
    "city": {"crs", "origin_lat_lon", "building"},
    "terrain": {"grid", "cell_m", "origin_m"},
    "hazard": {"position_m"},
    "area": {"bounds_m"},
    "sampling": {"interval_m"},
}
BUILDING_KEYS = {"id", "shape", "center_m", "size_m", "height_m", "base_m", "yaw_deg", "sides"}
INTERVAL_M = (0.1, 100.0)  # as plan coverage --interval-m


def _floats(value, n, where):
    if isinstance(value, bool | str) or not isinstance(value, list | tuple):
        raise InputError(f"{where} must be a list of {n} numbers")
    try:
        out = [float(v) for v in value if not isinstance(v, bool | str)]
    except (TypeError, ValueError):
        raise InputError(f"{where} must be a list of {n} numbers") from None
    if len(out) != len(value) or len(out) != n or not all(np.isfinite(out)):
        raise InputError(f"{where} must be a list of {n} finite numbers")
    return out


def _number(value, where: str, low: float, high: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not low <= value <= high:
        raise InputError(f"{where} must be a number within {low:g}..{high:g}, got {value!r}")
    return float(value)


def _known(table, allowed: set[str], where: str) -> dict:
    """``table`` if it is a table holding only ``allowed`` keys; else one clear error."""
    if not isinstance(table, dict):
        raise InputError(f"{where} must be a table")
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise InputError(f"{where}: unknown key {unknown[0]!r}; expected one of {', '.join(sorted(allowed))}")
    return table


def _array_of_tables(value, allowed: set[str], where: str) -> list[dict]:
    if not isinstance(value, list):
        raise InputError(f"{where} must be an array of tables ([[...]])")
    return [_known(t, allowed, f"{where} #{i + 1}") for i, t in enumerate(value)]


def load_scenario(path: str | Path) -> Scenario:
    path = Path(path)
    data = _known(read_toml(path, "scenario file"), set(SCHEMA), str(path))
    city_t = _known(data.get("city", {}), SCHEMA["city"], f"{path}: [city]")
    if city_t.get("crs", "local") != "local":
        raise InputError(f'{path}: [city] crs must be "local" (use --map for projected or OSM data)')
    lat, lon = _floats(city_t.get("origin_lat_lon", DEFAULT_ORIGIN), 2, f"{path}: [city] origin_lat_lon")
    if not (-90 <= lat <= 90 and -180 <= lon <= 180):
        raise InputError(f"{path}: [city] origin_lat_lon [{lat:g}, {lon:g}] is not a latitude, longitude")
    terrain = None
    if "terrain" in data:
        t = _known(data["terrain"], SCHEMA["terrain"], f"{path}: [terrain]")
        grid = path.parent / str(t.get("grid", ""))
        try:
            heights = np.load(grid, allow_pickle=False)
        except (OSError, ValueError, EOFError) as exc:
            raise InputError(f"{path}: [terrain] grid {grid}: {exc}") from None
        if heights.ndim != 2 or not np.issubdtype(heights.dtype, np.number) or not np.isfinite(heights).all():
            raise InputError(f"{path}: [terrain] grid must be a finite 2D array")
        origin = tuple(_floats(t.get("origin_m", [0, 0]), 2, f"{path}: [terrain] origin_m"))
        cell = _number(t.get("cell_m", 1.0), f"{path}: [terrain] cell_m", 0.01, 1000.0)
        terrain = Terrain(heights.astype(float), cell, origin)
    buildings = []
    for i, b in enumerate(
        _array_of_tables(city_t.get("building", []), BUILDING_KEYS, f"{path}: [[city.building]]")
    ):
        where = f"{path}: [[city.building]] #{i + 1}"
        if "shape" not in b or "center_m" not in b or "size_m" not in b or "height_m" not in b:
            raise InputError(f"{where} needs shape, center_m, size_m and height_m")
        size = b["size_m"] if isinstance(b["size_m"], list) else [b["size_m"]]
        centre = _floats(b["center_m"], 2, f"{where} center_m")
        height = _number(b["height_m"], f"{where} height_m", 0.01, 10_000.0)
        base = _number(b.get("base_m", 0.0), f"{where} base_m", -1000.0, 10_000.0)
        yaw = _number(b.get("yaw_deg", 0.0), f"{where} yaw_deg", -360.0, 360.0)
        sides = b.get("sides")
        if sides is not None and (
            isinstance(sides, bool) or not isinstance(sides, int) or not 3 <= sides <= 64
        ):
            raise InputError(f"{where} sides must be a whole number within 3..64, got {sides!r}")
        solids = shape_buildings(
            str(b.get("id", f"b{i}")),
            str(b["shape"]),
            centre,
            _floats(size, len(size), f"{where} size_m"),
            height,
            base,
            yaw,
            sides,
        )
        if terrain is not None:  # the solid stands on the lowest ground under its footprint
            ring = np.asarray(solids[0].footprint.exterior.coords)
            ground = float(np.min(terrain.height_at(ring[:, 0], ring[:, 1])))
            solids = [replace(s, base_m=s.base_m + ground, top_m=s.top_m + ground) for s in solids]
        buildings += solids
    hazards = tuple(
        Hazard(tuple(_floats(h.get("position_m"), 3, f"{path}: [[hazard]] #{k + 1} position_m")))
        for k, h in enumerate(
            _array_of_tables(data.get("hazard", []), SCHEMA["hazard"], f"{path}: [[hazard]]")
        )
    )
    if "area" not in data:
        raise InputError(f"{path}: [area] bounds_m is required (what must be covered)")
    area_t = _known(data["area"], SCHEMA["area"], f"{path}: [area]")
    x0, y0, x1, y1 = _floats(area_t.get("bounds_m"), 4, f"{path}: [area] bounds_m")
    if x1 <= x0 or y1 <= y0:
        raise InputError(
            f"{path}: [area] bounds_m must be [xmin, ymin, xmax, ymax] with xmin < xmax, ymin < ymax"
        )
    area = shapely.box(x0, y0, x1, y1)
    sampling = _known(data.get("sampling", {}), SCHEMA["sampling"], f"{path}: [sampling]")
    interval = _number(sampling.get("interval_m", 2.0), f"{path}: [sampling] interval_m", *INTERVAL_M)
    city = City(
        tuple(buildings),
        LocalFrame(lat, lon),
        terrain=terrain,
        hazards=hazards,
        report=LoadReport(),
        name=path.stem,
    )
    return Scenario(city, area, interval, path.stem)
