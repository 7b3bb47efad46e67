"""Heights and roof slopes from OpenStreetMap tags.

Order of trust: ``height`` (or ``building:height``), else ``building:levels`` at
``level_height_m`` per level plus ``roof:height``, else a default that the loader counts
and reports. A raised part's base comes from ``min_height``, else ``building:min_level``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass

import shapely
from shapely.geometry import Polygon

_FEET_INCHES = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*'\s*(?:(\d+(?:\.\d+)?)\s*\")?\s*$")
_NUMBER_UNIT = re.compile(r"^\s*(-?\d+(?:[.,]\d+)?)\s*(m|metres|meters|ft|feet|km)?\s*$", re.I)
_UNIT_M = {None: 1.0, "m": 1.0, "metres": 1.0, "meters": 1.0, "ft": 0.3048, "feet": 0.3048, "km": 1000.0}

PITCHED_ROOFS = {
    "gabled",
    "hipped",
    "half-hipped",
    "pyramidal",
    "skillion",
    "gambrel",
    "mansard",
    "saltbox",
    "side_hipped",
    "cone",
    "round",
    "dome",
    "onion",
    "crosspitched",
}


def parse_length_m(value: str | None) -> float | None:
    """An OSM length ("12", "12.5 m", "40 ft", "12'6\"") in metres, or None if unreadable.

    >>> parse_length_m("12'6\\"")
    3.81
    """
    if value is None:
        return None
    match = _FEET_INCHES.match(value)
    if match:
        feet = float(match.group(1)) + float(match.group(2) or 0) / 12.0
        return round(feet * 0.3048, 4)
    match = _NUMBER_UNIT.match(value)
    if not match:
        return None
    number = float(match.group(1).replace(",", "."))
    unit = match.group(2).lower() if match.group(2) else None
    metres = number * _UNIT_M[unit]
    return metres if math.isfinite(metres) else None


def parse_number(value: str | None) -> float | None:
    if value is None:
        return None
    try:
        number = float(value.replace(",", "."))
    except ValueError:
        return None
    return number if math.isfinite(number) and number >= 0 else None


@dataclass(frozen=True)
class HeightRules:
    """How heights are derived where OSM does not say."""

    level_height_m: float = 3.0
    default_height_m: float = 10.0


@dataclass(frozen=True)
class Heights:
    base_m: float
    top_m: float
    source: str  # tag | levels | default
    roof_height_m: float


def heights_from_tags(tags: Mapping[str, str], rules: HeightRules = HeightRules()) -> Heights:
    """Base and top of a building from its tags, with where the top came from."""
    roof_height = parse_length_m(tags.get("roof:height"))
    if roof_height is None:
        roof_levels = parse_number(tags.get("roof:levels"))
        roof_height = roof_levels * rules.level_height_m if roof_levels is not None else 0.0
    top = parse_length_m(tags.get("height")) or parse_length_m(tags.get("building:height"))
    source = "tag"
    if top is None or top <= 0:
        levels = parse_number(tags.get("building:levels"))
        if levels is not None and levels > 0:
            top, source = levels * rules.level_height_m + roof_height, "levels"
        else:
            top, source = rules.default_height_m, "default"
    base = parse_length_m(tags.get("min_height"))
    if base is None:
        min_level = parse_number(tags.get("building:min_level"))
        base = min_level * rules.level_height_m if min_level is not None else 0.0
    return Heights(base_m=max(base, 0.0), top_m=top, source=source, roof_height_m=roof_height)


def roof_slope_deg(
    shape: str, footprint: Polygon, roof_height_m: float, roof_angle_deg: float | None
) -> float:
    """Roof slope from the roof's shape, angle or height; NaN where pitched but unknown.

    A pitched roof of known height rises over half the shorter side of the footprint's
    minimum rotated rectangle (the whole side for a skillion).
    """
    if shape in ("", "flat"):
        return 0.0
    if roof_angle_deg is not None:
        return float(roof_angle_deg)
    if shape not in PITCHED_ROOFS or roof_height_m <= 0:
        return math.nan if shape in PITCHED_ROOFS else 0.0
    rect = shapely.minimum_rotated_rectangle(footprint)
    xy = shapely.get_coordinates(rect)[:4]
    sides = [math.dist(xy[0], xy[1]), math.dist(xy[1], xy[2])]
    run = min(sides) if shape == "skillion" else min(sides) / 2.0
    if run <= 0:
        return math.nan
    return math.degrees(math.atan2(roof_height_m, run))
