"""Random bytes and random JSON and TOML structures into the loaders: every outcome is
either a valid result or one clear ``InputError`` naming the file, never a traceback of
another kind and never a hang."""

from __future__ import annotations

import json

from hypothesis import given, settings
from hypothesis import strategies as st

from missions.formats import read_mission_file
from missions.procedures.procedure_file import load_procedure
from planning.errors import InputError
from planning.params import read_toml

scalars = st.none() | st.booleans() | st.integers(-(2**40), 2**40) | st.floats() | st.text(max_size=8)
json_values = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=20,
)
PLAN_KEYS = "fileType mission geoFence rallyPoints items polygons circles points params command frame type"
plan_keys = st.sampled_from([*PLAN_KEYS.split(), "doJumpId", "polygon", "circle", "center", "radius"])
plan_like = st.recursive(
    scalars | st.just("Plan") | st.just("SimpleItem"),
    lambda inner: st.lists(inner, max_size=7) | st.dictionaries(plan_keys, inner, max_size=5),
    max_leaves=30,
)


def _loads_or_refuses(load, path) -> None:
    try:
        load(path)
    except InputError as exc:
        assert str(path) in str(exc) or "procedure" in str(exc).lower()


@settings(max_examples=60)
@given(data=st.binary(max_size=400), suffix=st.sampled_from([".plan", ".waypoints"]))
def test_random_bytes_as_a_mission_file(tmp_path_factory, data, suffix):
    path = tmp_path_factory.mktemp("fuzz") / f"m{suffix}"
    path.write_bytes(data)
    _loads_or_refuses(read_mission_file, path)


@settings(max_examples=80)
@given(doc=plan_like | json_values)
def test_random_json_structures_as_a_plan(tmp_path_factory, doc):
    path = tmp_path_factory.mktemp("fuzz") / "m.plan"
    path.write_text(json.dumps({"fileType": "Plan", "mission": doc} if isinstance(doc, list) else doc))
    _loads_or_refuses(read_mission_file, path)


def test_deep_nesting_is_refused(tmp_path):
    path = tmp_path / "deep.plan"
    path.write_text("[" * 100_000 + "]" * 100_000)
    _loads_or_refuses(read_mission_file, path)


@settings(max_examples=60)
@given(data=st.binary(max_size=300))
def test_random_bytes_as_toml(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("fuzz") / "p.toml"
    path.write_bytes(data)
    _loads_or_refuses(read_toml, path)
    _loads_or_refuses(load_procedure, path)
