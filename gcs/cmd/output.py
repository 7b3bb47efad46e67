"""Printing results: one JSON object with ``--json``, readable lines otherwise."""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager, redirect_stdout

import numpy as np


def _default(obj):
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


def print_json(data: dict) -> None:
    json.dump(json_safe(data), sys.stdout, default=_default, allow_nan=False)
    sys.stdout.write("\n")


def dumps(data: dict) -> str:
    return json.dumps(json_safe(data), default=_default, indent=2, allow_nan=False)


@contextmanager
def stdout_to_stderr() -> Iterator[None]:
    """Everything written to file descriptor 1 inside goes to 2 instead, from Python or
    from a library's C code: what a ``--json`` run prints on stdout must be its one JSON
    object. Ray, for one, prints a dead worker's report on the driver's stdout even with
    ``log_to_driver=False``."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        with redirect_stdout(sys.stderr):  # and sys.stdout, wherever it was pointed
            yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
