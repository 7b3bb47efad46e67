"""Read and write mission files by their name: .plan, .waypoints (read/write), .kml, .geojson (write)."""

from __future__ import annotations

from pathlib import Path

from missions.airframe import Airframe
from missions.autopilot import Autopilot
from missions.formats.geo_export import write_geojson, write_kml
from missions.formats.qgc_plan import read_plan, write_plan
from missions.formats.wpl import read_waypoints, write_waypoints
from missions.items import Mission
from planning.errors import InputError


def read_mission_file(path: str | Path) -> dict[str, Mission]:
    """{"mission": ..., "fence": ..., "rally": ...} (types a format lacks are empty).

    The readers name what they check (a field, an item, a line); anything else a file can
    hold that does not fit (a list where an object belongs, text where a number does,
    nesting deep enough to exhaust the parser) ends here as one line naming the file."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: mission file not found")
    suffix = path.suffix.lower()
    try:
        if suffix == ".plan":
            return read_plan(path)
        if suffix in (".waypoints", ".txt", ".mission"):
            return {"mission": read_waypoints(path), "fence": Mission((), 1), "rally": Mission((), 2)}
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not a text file (byte {exc.start} is not UTF-8)") from None
    except (
        TypeError,
        ValueError,
        KeyError,
        AttributeError,
        IndexError,
        OverflowError,
        RecursionError,
    ) as exc:
        raise InputError(f"{path}: malformed mission file ({type(exc).__name__}: {exc})") from None
    raise InputError(f"{path}: unknown mission format; expected .plan or .waypoints")


def write_mission_file(
    path: str | Path,
    missions: dict[str, Mission],
    firmware: Autopilot = Autopilot.PX4,
    vehicle: Airframe = Airframe.COPTER,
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
