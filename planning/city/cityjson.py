"""CityJSON (1.0-2.0) buildings -> ``City``: footprints with the heights of a 3D model.

A 2D footprint map knows where roofs end but not how high they are, so it cannot tell
two row houses of different heights apart; a 3D model such as the Dutch 3D BAG (LoD1
blocks lifted from the same BGT footprints by 3dfier) can. Each ``Building`` (or
``BuildingPart``) object's lowest-LoD solid or surface gives the footprint, the union of
its faces at the top (flat LoD1 roofs; every face seen from above if none is flat), and
the heights: base at its lowest vertex, top at its highest. Heights stay in the file's
vertical datum (NAP for the Dutch data), the datum the airborne LiDAR is in.

Written here because cjio, the CityJSON library, reads and edits files but does not
produce 2D footprints; the format is plain JSON.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import shapely
from pyproj import CRS
from pyproj.exceptions import CRSError

from planning.city.assemble import RawBuilding, assemble_city
from planning.city.crs_choice import choose_crs
from planning.city.heights import HeightRules
from planning.city.json_doc import read_json
from planning.city.model import City, LoadReport
from planning.errors import InputError
from planning.geo import LocalFrame, ProjectedToLocal

BUILDING_TYPES = ("Building", "BuildingPart")
TOP_TOLERANCE_M = 0.01


def _horizontal_crs(name: str | None, path: Path) -> str:
    if not name:
        raise InputError(f"{path}: the CityJSON declares no referenceSystem; pass --map-crs EPSG:N")
    try:
        crs = CRS.from_user_input(name)
    except CRSError:
        raise InputError(f"{path}: unknown referenceSystem {name!r}") from None
    if crs.is_compound:  # e.g. EPSG:7415 = RD New + NAP height: the plan position is the first
        crs = crs.sub_crs_list[0]
    return crs.to_string()


def _surfaces(boundaries, geom_type: str):
    """Every surface (list of rings of vertex indices) of a CityJSON geometry."""
    if geom_type in ("MultiSurface", "CompositeSurface"):
        yield from boundaries
    elif geom_type == "Solid":
        for shell in boundaries:
            yield from shell
    elif geom_type in ("MultiSolid", "CompositeSolid"):
        for solid in boundaries:
            for shell in solid:
                yield from shell


def _footprint_and_heights(geometry: dict, vertices: np.ndarray):
    rings = [
        [vertices[np.asarray(ring, int)] for ring in surface]
        for surface in _surfaces(geometry.get("boundaries", []), geometry.get("type", ""))
        if surface and len(surface[0]) >= 3
    ]
    if not rings:
        return None
    z = np.concatenate([r[0][:, 2] for r in rings])
    top, base = float(z.max()), float(z.min())
    flat_top = [r for r in rings if np.all(np.abs(r[0][:, 2] - top) <= TOP_TOLERANCE_M)]
    faces = [shapely.Polygon(r[0][:, :2], [h[:, :2] for h in r[1:]]) for r in (flat_top or rings)]
    faces = [f if f.is_valid else shapely.make_valid(f) for f in faces]
    footprint = shapely.union_all([f for f in faces if f.area > 0]).buffer(0)
    if footprint.is_empty:
        return None
    return footprint, base, top


def _vertices(doc: dict, path) -> np.ndarray:
    """The file's vertices in metres: CityJSON stores integers with a scale and translation."""
    try:
        vertices = np.asarray(doc.get("vertices", []), float)
        if vertices.ndim != 2 or vertices.shape[1] != 3:
            raise ValueError
        transform = doc.get("transform")
        if transform:
            vertices = vertices * np.asarray(transform["scale"], float) + np.asarray(
                transform["translate"], float
            )
    except (ValueError, TypeError, KeyError):
        raise InputError(
            f"{path}: vertices must be [x, y, z] triples; a transform needs a 3-number scale and translate"
        ) from None
    return vertices


def load_cityjson(
    path: Path,
    frame: LocalFrame | None = None,
    crs: str | None = None,
    rules: HeightRules = HeightRules(),
    force_crs: bool = False,
) -> City:
    doc = read_json(Path(path))
    if not isinstance(doc, dict) or doc.get("type") != "CityJSON":
        raise InputError(f'{path}: not a CityJSON file (no "type": "CityJSON")')
    vertices = _vertices(doc, path)
    report = LoadReport(source=str(path))
    raws = []
    objects = doc.get("CityObjects") or {}
    if not isinstance(objects, dict):
        raise InputError(f"{path}: CityObjects must be an object of id -> city object")
    for oid, obj in objects.items():
        if not isinstance(obj, dict) or obj.get("type") not in BUILDING_TYPES:
            continue
        geometry = obj.get("geometry", [])
        geoms = (
            [g for g in geometry if isinstance(g, dict) and g.get("boundaries")]
            if isinstance(geometry, list)
            else []
        )
        if not geoms:
            report.features_read += 1
            report.drop("building without geometry")
            continue
        try:
            lowest = min(geoms, key=lambda g: float(g.get("lod", 0)))
            found = _footprint_and_heights(lowest, vertices)
        except (IndexError, ValueError, TypeError) as exc:
            raise InputError(f"{path}: building {oid}: malformed geometry ({exc})") from None
        if found is None:
            report.features_read += 1
            report.drop("building without a footprint")
            continue
        footprint, base, top = found
        attrs = obj.get("attributes") or {}
        tags = {str(k): str(v) for k, v in attrs.items() if isinstance(v, str | int | float)}
        raws.append(RawBuilding(id=str(oid), geometry=footprint, tags=tags, heights=(base, top, "model")))
    if not raws:
        raise InputError(f"{path}: no Building objects with geometry")
    meta = doc.get("metadata") or {}
    declared = meta.get("referenceSystem")
    chosen = choose_crs(str(declared) if declared else None, crs, force_crs, Path(path), report)
    projected_crs = _horizontal_crs(chosen, Path(path))
    bounds = shapely.bounds([r.geometry for r in raws])
    centre = ((bounds[:, 0].min() + bounds[:, 2].max()) / 2, (bounds[:, 1].min() + bounds[:, 3].max()) / 2)
    projected = ProjectedToLocal(projected_crs, frame, centre)
    report.source_crs = projected_crs

    def to_local(xy: np.ndarray) -> np.ndarray:
        return projected.to_local(xy[:, 0], xy[:, 1])[:, :2]

    return assemble_city(raws, to_local, projected.frame, report, rules, name=Path(path).name)
