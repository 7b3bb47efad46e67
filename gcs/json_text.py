"""Results as JSON text: numpy values as plain numbers, NaN and infinities as null (JSON
has neither). What the command line prints with ``--json`` and a flight's record
(``procedure.json``) is written with, from whichever floor writes it."""

from __future__ import annotations

import json

import numpy as np


def numpy_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serializable: {type(obj).__name__}")


def json_safe(obj):
    """``obj`` with every NaN or infinite number as None: JSON has neither, and a value that
    was not measured (the inclination of a zone with too few points, the sigma of a
    rejected match) must not stop a run from writing its results."""
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, (float, np.floating)):
        return float(obj) if np.isfinite(obj) else None
    return obj


def dumps(data: dict) -> str:
    return json.dumps(json_safe(data), default=numpy_default, indent=2, allow_nan=False)
