"""A form for a parameter dataclass, built from its fields: one input per number or word,
filled with the defaults (the thesis's), nested tables flattened as ``camera.aov_deg``.

Validation is the dataclass's own: ``value()`` builds it through
``planning.params.params_from_mapping`` (the same path as a TOML file), so the form
refuses exactly what a parameter file would, with the same message.
"""

from __future__ import annotations

import dataclasses
import typing

from textual.app import ComposeResult
from textual.containers import Grid
from textual.widgets import Input, Label

from planning.errors import InputError
from planning.params import params_from_mapping


def leaves(cls, prefix: str = "") -> list[tuple[str, object, object]]:
    """(dotted name, annotation, default) of every leaf field of ``cls``."""
    hints = typing.get_type_hints(cls)
    out = []
    for f in dataclasses.fields(cls):
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()  # type: ignore[misc]
        if dataclasses.is_dataclass(hints[f.name]):
            out += leaves(hints[f.name], f"{prefix}{f.name}.")
        elif typing.get_origin(hints[f.name]) is not tuple:
            out.append((prefix + f.name, hints[f.name], default))
    return out


def _parse(text: str, annotation) -> object:
    text = text.strip()
    if text == "":
        return None
    options = [a for a in typing.get_args(annotation) if a is not type(None)] or [annotation]
    kind = options[0]
    if kind is int:
        return int(text)
    if kind is float:
        return float(text)
    if kind is bool:
        return text.lower() in ("1", "true", "yes", "on")
    return text


def build(cls, values: dict[str, object], where: str):
    """``cls`` from dotted values (only those given override the defaults)."""
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, object] = {}
    for f in dataclasses.fields(cls):
        if dataclasses.is_dataclass(hints[f.name]):
            sub = {k.split(".", 1)[1]: v for k, v in values.items() if k.startswith(f.name + ".")}
            kwargs[f.name] = build(hints[f.name], sub, f"{where} {f.name}")
        elif f.name in values:
            kwargs[f.name] = values[f.name]
    nested = {k: v for k, v in kwargs.items() if dataclasses.is_dataclass(v)}
    plain = params_from_mapping(cls, {k: v for k, v in kwargs.items() if k not in nested}, where)
    return dataclasses.replace(plain, **nested) if nested else plain


class ParamsForm(Grid):
    def __init__(self, cls, title: str, **kwargs) -> None:
        super().__init__(**kwargs)
        self.cls, self.title = cls, title
        self.fields = leaves(cls)

    def compose(self) -> ComposeResult:
        for name, _annotation, default in self.fields:
            yield Label(name)
            yield Input("" if default is None else str(default), id=f"{self.id}-{name.replace('.', '-')}")

    def value(self):
        """The parameters as typed; ``InputError`` naming the field on bad input."""
        values: dict[str, object] = {}
        for name, annotation, default in self.fields:
            text = self.query_one(f"#{self.id}-{name.replace('.', '-')}", Input).value
            try:
                parsed = _parse(text, annotation)
            except ValueError:
                raise InputError(f"{self.title} {name}: {text!r} is not a {annotation}") from None
            if parsed is not None or default is None:
                values[name] = parsed
        return build(self.cls, values, self.title)
