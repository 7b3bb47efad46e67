"""Parameter files as ground stations write them, read with one clear error per bad line.

- MAVProxy and ArduPilot's own defaults (``.parm``): ``NAME VALUE`` per line;
- Mission Planner (``.param``): ``NAME,VALUE``;
- QGroundControl (``.params``): ``SYSID<TAB>COMPID<TAB>NAME<TAB>VALUE<TAB>TYPE``.

``#`` starts a comment in each. Files are written in the first form, which all three read,
with every value as the vehicle holds it: integers whole, reals in the fewest digits that
read back as the same float32.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from gcs.conventions import float32
from gcs.params import ParamValue
from planning.atomic_file import write_text_atomic
from planning.errors import InputError

NAME = re.compile(r"^[A-Za-z0-9_]{1,16}$")
# what an autopilot keeps for itself (counters, mission and fence sizes, calibrations of
# the moment): a saved file holds them, loading one must not set them back (as MAVProxy)
KEPT_BY_THE_VEHICLE = re.compile(
    r"^(STAT_\w+|SYS_NUM_RESETS|FORMAT_VERSION|SYSID_SW_\w+|CMD_TOTAL|CMD_INDEX|MIS_TOTAL"
    r"|FENCE_TOTAL|RALLY_TOTAL|LOG_LASTFILE|GND_ABS_PRESS\d?|GND_TEMP|ARSPD\d?_OFFSET)$"
)


def read_param_file(path: str | Path) -> dict[str, float]:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: parameter file not found") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a directory, not a parameter file") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not a text file (byte {exc.start} is not UTF-8)") from None
    out: dict[str, float] = {}
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        fields = line.split("\t") if line.count("\t") >= 4 else re.split(r"[,\s]+", line)
        if len(fields) >= 5 and line.count("\t") >= 4:  # QGroundControl
            name, value = fields[2].strip(), fields[3].strip()
        elif len(fields) == 2:
            name, value = fields
        else:
            raise InputError(f"{path}:{n}: expected NAME VALUE, got {raw.strip()!r}")
        if not NAME.match(name):
            raise InputError(f"{path}:{n}: {name!r} is not a parameter name (1 to 16 of A-Z, 0-9, _)")
        try:
            number = float(value)
        except ValueError:
            raise InputError(f"{path}:{n}: {name} = {value!r} is not a number") from None
        if not math.isfinite(number):
            raise InputError(f"{path}:{n}: {name} = {value} is not a finite number")
        if name.upper() in out:
            raise InputError(f"{path}:{n}: {name.upper()} is given twice")
        out[name.upper()] = number
    if not out:
        raise InputError(f"{path}: no parameters in the file")
    return out


def format_value(p: ParamValue) -> str:
    """Integers whole; reals in the fewest digits that read back as the same float32."""
    if p.is_integer:
        return str(int(p.value))
    return np.format_float_positional(np.float32(p.value), unique=True, trim="-")


def same_value(a: float, b: float) -> bool:
    """Equal as a vehicle holds them: to float32's precision (a file written with six or
    seven digits is not a change)."""
    return abs(a - b) <= 1e-6 * max(abs(a), abs(b)) or float32(a) == float32(b)


def write_param_file(path: str | Path, params: dict[str, ParamValue]) -> Path:
    lines = [f"{name} {format_value(p)}" for name, p in sorted(params.items())]
    return write_text_atomic(path, "\n".join(lines) + "\n")
