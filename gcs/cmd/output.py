"""Printing results: one JSON object with ``--json``, readable lines otherwise."""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager, redirect_stdout

from gcs.json_text import json_safe, numpy_default


def print_json(data: dict) -> None:
    json.dump(json_safe(data), sys.stdout, default=numpy_default, allow_nan=False)
    sys.stdout.write("\n")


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
