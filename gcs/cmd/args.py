"""Parsing the coordinate arguments of the command line, with errors that name the flag."""

from __future__ import annotations

import math

from planning.errors import InputError


def floats(text: str, count: int, flag: str) -> tuple[float, ...]:
    parts = [p.strip() for p in text.split(",")]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise InputError(f"{flag} expects {count} comma-separated numbers, got {text!r}")
    return values


def points(text: str, count: int | None, dims: int, flag: str) -> tuple[tuple[float, ...], ...]:
    """``count`` points (or, with None, at least 3) of ``dims`` numbers, separated by ';'."""
    items = [s for s in text.split(";") if s.strip()]
    if count is None and len(items) < 3:
        raise InputError(f"{flag} expects at least 3 points separated by ';', got {len(items)}")
    if count is not None and len(items) != count:
        raise InputError(f"{flag} expects {count} points separated by ';', got {len(items)}")
    return tuple(floats(s, dims, flag) for s in items)


def wait_seconds(text: str) -> float:
    """An argparse type for a wait: a finite number of seconds within 0..3600 (``inf``
    would wait forever and ``nan`` compares false with every deadline, so neither ends)."""
    import argparse

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not math.isfinite(value) or not 0 < value <= 3600:
        raise argparse.ArgumentTypeError(f"{text!r}: expected seconds within 0..3600")
    return value


def number_within(low: float, high: float, unit: str):
    """An argparse type for a finite number within ``low``..``high`` (``unit`` for the message)."""
    return _bounded(float, low, high, f"{{low:g}}..{{high:g}} {unit}", "a number")


def integer_within(low: int, high: int, what: str):
    """An argparse type for a whole number within ``low``..``high`` (``what`` for the message)."""
    return _bounded(int, low, high, f"{what} within {{low}}..{{high}}", "a whole number")


def _bounded(cast, low, high, expected: str, kind: str):
    import argparse

    def parse(text: str):
        try:
            value = cast(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {kind}") from None
        if not math.isfinite(value) or not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{text!r}: expected {expected.format(low=low, high=high)}")
        return value

    return parse
