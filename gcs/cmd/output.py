"""Printing results: one JSON object with ``--json``, readable lines otherwise."""

from __future__ import annotations

import json
import sys

import numpy as np


def _default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serializable: {type(obj).__name__}")


def print_json(data: dict) -> None:
    json.dump(data, sys.stdout, default=_default, allow_nan=False)
    sys.stdout.write("\n")


def dumps(data: dict) -> str:
    return json.dumps(data, default=_default, indent=2, allow_nan=False)
