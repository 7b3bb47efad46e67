"""The landing check's parameters as TOML tables, one per stage, read and written.

One table per stage of the check (``perception.pipeline``): ``[filters]``,
``[contour]``, ``[match]`` and ``[zone]`` (the zone's slope, roughness and obstacle
limits). ``vantage land-check --params`` and procedure files read the same tables, so
a file tuned on the bench flies unchanged. ``[landing]`` is the name procedure files
gave ``[zone]`` before the land-check read it too; it is still read, never with both.
"""

from __future__ import annotations

import dataclasses
import enum
import json
from pathlib import Path

from perception.landing import LandingParams
from perception.matching import MatchParams
from perception.params import ContourParams, FilterParams
from perception.pipeline import LandingCheckParams
from planning.errors import InputError
from planning.param_bounds import bounds_of
from planning.params import params_from_mapping, read_toml

# table (and LandingCheckParams field) -> its stage's parameters, in the order the check runs
CHECK_TABLES: dict[str, type] = {
    "filters": FilterParams,
    "contour": ContourParams,
    "match": MatchParams,
    "zone": LandingParams,
}
FORMER_NAMES = {"landing": "zone"}
UNITS = {"_m": "m", "_mm": "mm", "_deg": "deg", "_s": "s"}


def check_params_from(data: dict, source: Path | str, **top_level) -> LandingCheckParams:
    """``LandingCheckParams`` from the check's tables in ``data`` (other keys are the
    caller's to refuse), each key checked against its stage's dataclass."""
    key = {name: name for name in CHECK_TABLES}  # the table each stage is read from
    for former, name in FORMER_NAMES.items():
        if former in data:
            if name in data:
                raise InputError(f"{source}: [{former}] is the former name of [{name}]; give one of them")
            key[name] = former
    tables = {}
    for name, cls in CHECK_TABLES.items():
        values = data.get(key[name], {})
        if not isinstance(values, dict):
            raise InputError(f"{source}: [{key[name]}] must be a table")
        tables[name] = params_from_mapping(cls, values, f"{source} [{key[name]}]")
    return LandingCheckParams(**tables, **top_level)


def load_check_params(path: str | Path | None, **top_level) -> LandingCheckParams:
    """The check's parameters from a file holding only its tables (defaults without one)."""
    if path is None:
        return LandingCheckParams(**top_level)
    data = read_toml(path, "parameter file")
    known = set(CHECK_TABLES) | set(FORMER_NAMES)
    unknown = sorted(set(data) - known)
    if unknown:
        raise InputError(
            f"{path}: unknown table or key [{unknown[0]}]; the landing check reads "
            + ", ".join(f"[{t}]" for t in CHECK_TABLES)
        )
    return check_params_from(data, path, **top_level)


def defaults_toml(params: LandingCheckParams | None = None) -> str:
    """Every table and key of the check with its value, each with its unit and range."""
    params = params or LandingCheckParams()
    lines = [
        "# vantage land-check --params FILE: the landing check's parameters by stage.",
        "# Every key is optional; a procedure file takes the same tables.",
    ]
    for name, cls in CHECK_TABLES.items():
        stage = getattr(params, name)
        lines += ["", f"[{name}]  # {cls.__module__}.{cls.__name__}"]
        bounds = bounds_of(cls)
        for f in dataclasses.fields(cls):
            value = getattr(stage, f.name)
            note = [unit_of(f.name)] if unit_of(f.name) else []
            if f.name in bounds:
                note.append(f"within {bounds[f.name]}")
            if isinstance(value, enum.Enum):
                note.append("one of " + ", ".join(str(v.value) for v in type(value)))
            lines.append(f"{f.name} = {_toml_value(value)}" + (f"  # {', '.join(note)}" if note else ""))
    return "\n".join(lines) + "\n"


def unit_of(name: str) -> str:
    """The unit a parameter's name ends in (``alpha_m``: m), or "" for a ratio or count."""
    return next((unit for suffix, unit in UNITS.items() if name.endswith(suffix)), "")


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):  # an enum's value too; JSON's string escapes are TOML's
        return json.dumps(str(value))
    return str(value)
