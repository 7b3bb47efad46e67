"""A perch-and-stare procedure file (TOML): the map, the target, where the vehicle stands,
and the parameters of each stage. Paths are relative to the file.

    map = "../osm/singapore_cbd_buildings.geojson"
    [target]
    poi = [1.28410, 103.85150, 0.0]          # lat, lon, alt (m); or poi_local = [x, y, z]
                                             # or foi_local = [[x, y, z], ... 4 corners]
    [vehicle]
    home = [1.28405, 103.85148]              # lat, lon where it stands (its local origin)
    [procedure]   # missions.procedures.params.ProcedureParams
    [perch]       # planning.perch.params.PerchParams (thesis table 3.1)
    [filters]     # the landing check's tables (perception.params_file), as
    [contour]     # `vantage land-check --params` reads them and --print-params
    [match]       # writes them
    [zone]        # ([landing], its former name, is still read)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from missions.procedures.clock import SYSTEM_CLOCK, Clock
from missions.procedures.journal import Transition
from missions.procedures.params import ProcedureParams
from missions.procedures.perch_and_stare import ApprovalRequest, PerchAndStare
from missions.procedures.vehicle_protocol import VehicleLike
from perception.params_file import CHECK_TABLES, FORMER_NAMES, check_params_from
from perception.pipeline import LandingCheckParams
from planning.city.model import City
from planning.city.on_map import check_near_map
from planning.errors import InputError
from planning.params import params_from_mapping, read_toml
from planning.perch.params import PerchParams
from planning.perch.target import Foi, Poi

TARGET_KEYS = {"poi", "poi_local", "foi_local"}
KNOWN = {"map", "map_crs", "target", "vehicle", "procedure", "perch", *CHECK_TABLES, *FORMER_NAMES}


@dataclass(frozen=True)
class ProcedureSpec:
    source: Path
    map_path: Path
    map_crs: str | None
    target_table: dict
    home_lat_lon: tuple[float, float] | None
    procedure: ProcedureParams
    perch: PerchParams
    check: LandingCheckParams

    def target(self, city: City):
        t, where = self.target_table, f"{self.source} [target]"
        unknown = sorted(set(t) - TARGET_KEYS)
        if unknown:
            raise InputError(
                f"{where}: unknown key {unknown[0]!r}; expected one of {', '.join(sorted(TARGET_KEYS))}"
            )
        given = [k for k in ("poi", "poi_local", "foi_local") if k in t]
        if len(given) != 1:
            raise InputError(f"{where}: give exactly one of poi, poi_local, foi_local")
        try:
            value = np.asarray(t[given[0]], float)
        except (TypeError, ValueError):
            raise InputError(f"{where}: {given[0]} must be numbers, got {t[given[0]]!r}") from None
        if not np.isfinite(value).all():
            raise InputError(f"{where}: {given[0]} must be finite numbers")
        if given[0] == "poi":
            if value.shape != (3,):
                raise InputError(f"{where}: poi is [lat, lon, alt_m]")
            _check_lat_lon(value[:2], f"{where}: poi")
            local = city.frame.to_local(*value)
            check_near_map(city, local[:2], f"{where}: poi")
            return Poi(tuple(float(v) for v in local))
        if given[0] == "poi_local":
            if value.shape != (3,):
                raise InputError(f"{where}: poi_local is [x, y, z] in metres")
            return Poi(tuple(float(v) for v in value))
        if value.shape != (4, 3):
            raise InputError(f"{where}: foi_local is four [x, y, z] corners")
        return Foi(tuple(tuple(float(v) for v in c) for c in value))

    def build(
        self,
        vehicle: VehicleLike,
        city: City,
        work_dir: str | Path,
        approve: Callable[[ApprovalRequest], bool],
        *,
        target=None,
        home_map_m=None,
        params: ProcedureParams | None = None,
        check: LandingCheckParams | None = None,
        on_transition: Callable[[Transition], None] | None = None,
        clock: Clock = SYSTEM_CLOCK,
    ) -> PerchAndStare:
        """The procedure this file describes, flown by ``vehicle``: one place that turns a
        file into a run, for the CLI, the demo, the TUI and the tests. ``target`` and
        ``home_map_m`` default to the file's; ``params`` and ``check`` replace its tables;
        ``clock`` times every wait (a test's may run minutes in milliseconds)."""
        return PerchAndStare(
            vehicle,
            city,
            self.target(city) if target is None else target,
            self.home_map_m(city) if home_map_m is None else home_map_m,
            work_dir,
            approve,
            perch_params=self.perch,
            check_params=check or self.check,
            params=params or self.procedure,
            on_transition=on_transition,
            clock=clock,
        )

    def home_map_m(self, city: City, default_xy=None) -> np.ndarray:
        """Home in the map frame, standing on whatever is there (ground or roof)."""
        import shapely

        if self.home_lat_lon is not None:
            x, y, _ = city.frame.to_local(*self.home_lat_lon)
            check_near_map(city, (x, y), f"{self.source} [vehicle]: home")
        elif default_xy is not None:
            x, y = default_xy
        else:
            raise InputError(f"{self.source} [vehicle]: give home = [lat, lon]")
        hits = city.tree.query(shapely.Point(x, y), predicate="intersects") if len(city) else []
        z = float(city.top_m[hits].max()) if len(hits) else 0.0
        return np.array([float(x), float(y), z])


def _check_lat_lon(lat_lon, where: str) -> None:
    lat, lon = (float(v) for v in lat_lon)
    if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
        raise InputError(f"{where} [{lat:g}, {lon:g}] is not a latitude, longitude (-90..90, -180..180)")


def _table(data: dict, name: str, source: Path) -> dict:
    t = data.get(name, {})
    if not isinstance(t, dict):
        raise InputError(f"{source}: [{name}] must be a table")
    return t


def load_procedure(path: str | Path) -> ProcedureSpec:
    source = Path(path)
    data = read_toml(source, "procedure file")
    unknown = sorted(set(data) - KNOWN)
    if unknown:
        raise InputError(
            f"{source}: unknown key or table {unknown[0]!r}; expected {', '.join(sorted(KNOWN))}"
        )
    if "map" not in data or not isinstance(data["map"], str):
        raise InputError(f'{source}: map = "FILE" is required')
    map_path = (source.parent / data["map"]).resolve()
    if not map_path.exists():
        raise InputError(f"{source}: map {map_path} not found")
    vehicle = _table(data, "vehicle", source)
    home = vehicle.get("home")
    if home is not None and (
        not isinstance(home, list)
        or len(home) != 2
        or not all(isinstance(v, int | float) and not isinstance(v, bool) and np.isfinite(v) for v in home)
    ):
        raise InputError(f"{source} [vehicle]: home is [lat, lon], two finite numbers")
    if home is not None:
        _check_lat_lon(home, f"{source} [vehicle]: home")
    extra = sorted(set(vehicle) - {"home"})
    if extra:
        raise InputError(f"{source} [vehicle]: unknown key {extra[0]!r}")

    def params(cls, name):
        return params_from_mapping(cls, _table(data, name, source), f"{source} [{name}]")

    check = check_params_from(data, source)
    return ProcedureSpec(
        source,
        map_path,
        data.get("map_crs"),
        _table(data, "target", source),
        (float(home[0]), float(home[1])) if home is not None else None,
        params(ProcedureParams, "procedure"),
        params(PerchParams, "perch"),
        check,
    )
