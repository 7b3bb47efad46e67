"""Reading a JSON map document with one clear error for every way it can be malformed."""

from __future__ import annotations

import json
from pathlib import Path

from planning.errors import InputError


def _not_json(constant: str) -> float:
    raise ValueError(f"{constant} is not a JSON number")


def read_json(path: Path) -> object:
    """A JSON document; NaN/Infinity (Python's extension, not JSON) and nesting too deep to
    parse are refused as malformed, naming the file."""
    try:
        return json.loads(path.read_text(encoding="utf-8"), parse_constant=_not_json)
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except ValueError as exc:
        raise InputError(f"{path}: not valid JSON ({exc})") from None
    except RecursionError:
        raise InputError(f"{path}: not valid JSON (nested too deeply to read)") from None
