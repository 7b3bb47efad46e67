"""The range each numeric parameter may take, declared beside its default.

A parameter file is typed by hand; ``voxel_m = -1`` or ``particles = 0`` must be refused
with the file, table and key named, not discovered as a traceback (or a plan) later. The
range lives in the field's metadata so the dataclass stays the one place a parameter is
declared, and ``check_bounds`` runs from ``__post_init__`` so parameters built in code
(the TUI's form, tests) are held to the same ranges as those read from TOML.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from planning.errors import InputError

BOUNDS_KEY = "bounds"


@dataclass(frozen=True)
class Bounds:
    """Inclusive ``lo..hi``; a tuple-valued parameter is held to it element by element."""

    lo: float
    hi: float

    def holds(self, value: float) -> bool:
        return math.isfinite(value) and self.lo <= value <= self.hi

    def __str__(self) -> str:
        return f"{_number(self.lo)}..{_number(self.hi)}"


def _number(v: float) -> str:
    """1000000 as 1000000, not 1e+06; 0.001 as 0.001."""
    return str(int(v)) if float(v).is_integer() and abs(v) < 1e15 else f"{v:g}"


def within(default: Any, lo: float, hi: float, **kwargs: Any) -> Any:
    """A dataclass field holding ``default`` that must stay within ``lo..hi``."""
    return dataclasses.field(default=default, metadata={BOUNDS_KEY: Bounds(lo, hi)}, **kwargs)


def bounds_of(cls: type) -> dict[str, Bounds]:
    return {f.name: f.metadata[BOUNDS_KEY] for f in dataclasses.fields(cls) if BOUNDS_KEY in f.metadata}


def check_bounds(params: Any) -> None:
    """Refuse the first parameter outside its declared range, naming it and the range."""
    for name, bounds in bounds_of(type(params)).items():
        value = getattr(params, name)
        if value is None:
            continue
        values = value if isinstance(value, tuple) else (value,)
        for v in values:
            if isinstance(v, bool) or not isinstance(v, int | float) or not bounds.holds(v):
                raise InputError(f"{name} must be within {bounds}, got {value!r}")


class Bounded:
    """Mixin for parameter dataclasses: their declared ranges are checked on construction.

    A subclass with a ``__post_init__`` of its own calls ``super().__post_init__()``.
    """

    def __post_init__(self) -> None:
        check_bounds(self)
