"""Parameter dataclasses loaded from TOML, with one clear error per bad field.

Each stage has one frozen dataclass of parameters whose field defaults are the thesis
values; ``load_params`` overrides them from a TOML table and refuses unknown keys and
values of the wrong type, naming the file and the field.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import tomllib
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

from planning.errors import InputError

P = TypeVar("P")


def _coerce(value: Any, annotation: Any, where: str) -> Any:
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in typing.get_args(annotation) if a is not type(None)]
        if value is None:
            return None
        return _coerce(value, options[0], where)
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise InputError(f"{where}: expected a list, got {value!r}")
        (element, *_) = typing.get_args(annotation)
        return tuple(_coerce(v, element, where) for v in value)
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(f"{where}: expected a number, got {value!r}")
        if not math.isfinite(value):  # TOML has nan and inf; no parameter means either
            raise InputError(f"{where}: expected a finite number, got {value!r}")
        return float(value)
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(f"{where}: expected an integer, got {value!r}")
        return value
    if annotation is bool:
        if not isinstance(value, bool):
            raise InputError(f"{where}: expected true or false, got {value!r}")
        return value
    if annotation is str:
        if not isinstance(value, str):
            raise InputError(f"{where}: expected a string, got {value!r}")
        return value
    if isinstance(annotation, type) and issubclass(annotation, enum.Enum):
        try:
            return annotation(value)
        except ValueError:
            names = ", ".join(str(m.value) for m in annotation)
            raise InputError(f"{where}: expected one of {names}, got {value!r}") from None
    return value


def params_from_mapping(cls: type[P], values: dict[str, Any], where: str) -> P:
    """Build ``cls`` from ``values``, checking every key against the dataclass fields."""
    hints = typing.get_type_hints(cls)
    fields = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(values) - fields)
    if unknown:
        raise InputError(
            f"{where}: unknown parameter {unknown[0]!r}; expected one of {', '.join(sorted(fields))}"
        )
    kwargs = {k: _coerce(v, hints[k], f"{where}: {k}") for k, v in values.items()}
    try:
        return cls(**kwargs)
    except (TypeError, ValueError, InputError) as exc:
        raise InputError(f"{where}: {exc}") from None


def read_toml(path: str | Path, what: str = "file") -> dict:
    """A TOML file as a dict; a missing or malformed file is one clear error."""
    path = Path(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{path}: {what} not found") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a directory, not a {what}") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not a text file (byte {exc.start} is not UTF-8)") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML ({exc})") from None


def load_params(cls: type[P], path: str | Path | None, table: str | None = None) -> P:
    """Defaults of ``cls``, overridden by ``[table]`` (or the top level) of a TOML file."""
    if path is None:
        return cls()
    path = Path(path)
    data = read_toml(path, "parameter file")
    if table is not None:
        # a table this command does not read is a typo or a file meant for another one:
        # ignoring it would fly the defaults while the operator believes otherwise
        others = sorted(set(data) - {table})
        if others:
            raise InputError(f"{path}: unknown table or key [{others[0]}]; this command reads [{table}]")
        data = data.get(table, {})
        if not isinstance(data, dict):
            raise InputError(f"{path}: [{table}] must be a table")
    where = f"{path} [{table}]" if table else str(path)
    return params_from_mapping(cls, data, where)
