"""Read and write mission files by their name: .plan, .waypoints (read/write), .kml, .geojson (write)."""

from __future__ import annotations

from pathlib import Path

from missions.formats.geo_export import write_geojson, write_kml
from missions.formats.qgc_plan import read_plan, write_plan
from missions.formats.wpl import read_waypoints, write_waypoints
from missions.items import Mission
from planning.errors import InputError


def read_mission_file(path: str | Path) -> dict[str, Mission]:
    """{"mission": ..., "fence": ..., "rally": ...} (types a format lacks are empty)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: mission file not found")
    suffix = path.suffix.lower()
    if suffix == ".plan":
        return read_plan(path)
    if suffix in (".waypoints", ".txt", ".mission"):
        return {"mission": read_waypoints(path), "fence": Mission((), 1), "rally": Mission((), 2)}
    raise InputError(f"{path}: unknown mission format; expected .plan or .waypoints")


def write_mission_file(
    path: str | Path, missions: dict[str, Mission], firmware: str = "px4", vehicle: str = "copter"
) -> Path:
    path = Path(path)
    suffix = path.suffix.lower()
    mission = missions.get("mission") or Mission(())
    if suffix == ".plan":
        write_plan(path, missions, firmware, vehicle)
    elif suffix == ".waypoints":
        write_waypoints(path, mission)
    elif suffix == ".kml":
        write_kml(path, mission, path.stem)
    elif suffix in (".geojson", ".json"):
        write_geojson(path, mission, path.stem)
    else:
        raise InputError(f"{path}: unknown mission format; expected .plan, .waypoints, .kml or .geojson")
    return path
