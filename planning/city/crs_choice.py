"""Which CRS a map is read in: the one its file declares, unless the operator forces another.

A ``--map-crs`` given for a file that already declares a different CRS is almost always a
flag left over from another map; obeying it moved the Delft block (EPSG:28992) 5,000 km.
The declared CRS wins with a warning; ``force`` makes the given one win, also with one.
"""

from __future__ import annotations

from pathlib import Path

from pyproj import CRS
from pyproj.exceptions import CRSError

from planning.city.model import LoadReport
from planning.errors import InputError


def _crs(name: str, path: Path, what: str) -> CRS:
    try:
        return CRS.from_user_input(name)
    except CRSError:
        raise InputError(f"{path}: unknown {what} {name!r}") from None


def choose_crs(
    declared: str | None, given: str | None, force: bool, path: Path, report: LoadReport
) -> str | None:
    """The CRS to read ``path`` in (None: WGS84 longitude/latitude); disagreements warn."""
    if given is None:
        return declared
    _crs(given, path, "--map-crs")
    if declared is None:
        return given
    if _crs(declared, path, "declared CRS") == _crs(given, path, "--map-crs"):
        return declared
    if force:
        report.warnings.append(f"{path}: read in {given} (forced) although the file declares {declared}")
        return given
    report.warnings.append(
        f"{path}: the file declares {declared}; --map-crs {given} ignored (--force-map-crs to override)"
    )
    return declared
