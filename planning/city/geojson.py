"""GeoJSON building footprints -> ``City``.

Heights come from ``height_m`` or ``height`` properties (else OSM-style tags, else the
default); ``min_height_m``/``min_height`` raise a part. Coordinates are WGS84 unless the
file declares a CRS (the 2008 ``crs`` member) or the caller names one. Features marked
``parent_shell`` are outlines whose detail is in ``building_part`` features.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import shapely

from planning.city.assemble import RawBuilding, assemble_city, frame_at_centre
from planning.city.crs_choice import choose_crs
from planning.city.heights import HeightRules, parse_length_m
from planning.city.json_doc import read_json
from planning.city.model import City, LoadReport
from planning.errors import InputError
from planning.geo import LocalFrame, ProjectedToLocal

_TAG_ALIASES = {"roof_shape": "roof:shape", "roof_height_m": "roof:height", "name": "name"}


def _declared_crs(doc: dict) -> str | None:
    crs = doc.get("crs")
    if not isinstance(crs, dict):
        return None
    name = crs.get("properties", {}).get("name")
    if not isinstance(name, str):
        return None
    return name


def _is_lon_lat(name: str) -> bool:
    return "CRS84" in name or name.endswith(("EPSG::4326", "EPSG:4326"))


def _number(props: dict, *keys: str) -> float | None:
    for key in keys:
        value = props.get(key)
        if isinstance(value, int | float) and not isinstance(value, bool):
            return float(value)
        if isinstance(value, str):
            parsed = parse_length_m(value)
            if parsed is not None:
                return parsed
    return None


def _raw(index: int, feature: dict, path: Path, rules: HeightRules) -> RawBuilding | None:
    geometry = feature.get("geometry")
    if not isinstance(geometry, dict) or geometry.get("type") not in ("Polygon", "MultiPolygon"):
        return None
    try:
        geom = shapely.geometry.shape(geometry)
    except (ValueError, TypeError, KeyError, IndexError, shapely.errors.GEOSException):
        geom = shapely.Polygon()
    props = feature.get("properties") or {}
    tags = {str(k): str(v) for k, v in props.items() if v is not None and not isinstance(v, dict | list)}
    for alias, tag in _TAG_ALIASES.items():
        if alias in props and props[alias] is not None:
            tags[tag] = str(props[alias])
    top = _number(props, "height_m", "height")
    base = _number(props, "min_height_m", "min_height") or 0.0
    heights = (base, top, "tag") if top is not None else None
    fid = props.get("id", feature.get("id", props.get("gml_id", index)))
    return RawBuilding(
        id=f"f{fid}" if not isinstance(fid, str) else fid,
        geometry=geom,
        tags=tags,
        is_part=bool(props.get("building_part", False)),
        is_outline_with_parts=bool(props.get("parent_shell", False)),
        heights=heights,
        extra={"roof_height_m": _number(props, "roof_height_m", "roof:height") or 0.0},
    )


def load_geojson(
    path: Path,
    frame: LocalFrame | None = None,
    crs: str | None = None,
    rules: HeightRules = HeightRules(),
    force_crs: bool = False,
) -> City:
    doc = read_json(path)
    features = doc.get("features") if isinstance(doc, dict) else None
    if not isinstance(features, list):
        raise InputError(f"{path}: expected a GeoJSON FeatureCollection with 'features'")
    report = LoadReport(source=str(path))
    crs = choose_crs(_declared_crs(doc), crs, force_crs, path, report)
    if crs is not None and _is_lon_lat(crs):
        crs = None  # GeoJSON's own longitude, latitude
    raws = []
    for i, feature in enumerate(features):
        raw = _raw(i, feature, path, rules) if isinstance(feature, dict) else None
        if raw is None:
            report.features_read += 1
            report.drop("not a polygon feature")
        else:
            raws.append(raw)
    shaped = [r.geometry for r in raws if not r.geometry.is_empty]
    if not shaped:
        raise InputError(f"{path}: no polygon features found")
    bounds = shapely.bounds(shaped)
    if crs is None:
        if np.nanmax(np.abs(bounds[:, [1, 3]])) > 90 or np.nanmax(np.abs(bounds[:, [0, 2]])) > 180:
            raise InputError(
                f"{path}: coordinates are not longitude/latitude and no CRS is declared; "
                "pass --map-crs EPSG:N"
            )
        frame = frame or frame_at_centre(bounds)

        def to_local(xy: np.ndarray) -> np.ndarray:
            return frame.to_local(xy[:, 1], xy[:, 0])[:, :2]
    else:
        centre = (
            (np.nanmin(bounds[:, 0]) + np.nanmax(bounds[:, 2])) / 2,
            (np.nanmin(bounds[:, 1]) + np.nanmax(bounds[:, 3])) / 2,
        )
        projected = ProjectedToLocal(crs, frame, centre)
        frame = projected.frame
        report.source_crs = crs

        def to_local(xy: np.ndarray) -> np.ndarray:
            return projected.to_local(xy[:, 0], xy[:, 1])[:, :2]

    return assemble_city(raws, to_local, frame, report, rules, name=path.name)
