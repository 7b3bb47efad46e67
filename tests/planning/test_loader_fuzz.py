"""Random bytes and random TOML and JSON structures into every planning loader (maps,
scenarios, parameter files, procedures): each outcome is a valid result or one
``InputError``, never a traceback of another kind and never a hang."""

from __future__ import annotations

import contextlib
import json

import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gcs.cmd.plan_coverage import coverage_params
from missions.procedures.procedure_file import load_procedure
from perception.params import FilterParams
from planning.city import load_city
from planning.coverage.scenario import load_scenario
from planning.errors import InputError
from planning.params import load_params
from planning.perch.params import PerchParams
from tests.conftest import DATA

SINGAPORE = str(DATA / "osm" / "singapore_cbd_buildings.geojson")
FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

numbers = st.integers(-(2**31), 2**31) | st.floats(allow_nan=True, allow_infinity=True)
scalars = st.booleans() | numbers | st.text(max_size=6)
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=4), max_leaves=8)


def tables(names: list[str], keys: list[str]):
    """TOML documents whose tables and keys are mostly real ones, with values of any type."""
    key = st.sampled_from(keys) | st.text(min_size=1, max_size=5)
    body = st.dictionaries(
        key, values | st.lists(st.dictionaries(key, values, max_size=4), max_size=2), max_size=5
    )
    return st.dictionaries(st.sampled_from(names) | st.text(min_size=1, max_size=5), body, max_size=4)


def _refuses_or_loads(load, path) -> None:
    with contextlib.suppress(InputError):
        load(path)


SCENARIO_KEYS = "crs origin_lat_lon building shape center_m size_m height_m base_m yaw_deg sides grid cell_m"
SCENARIO_KEYS += " origin_m position_m bounds_m interval_m"


@FUZZ
@given(doc=tables(["city", "terrain", "hazard", "area", "sampling"], SCENARIO_KEYS.split()))
def test_random_scenarios(tmp_path, doc):
    path = tmp_path / "s.toml"
    path.write_text(tomli_w.dumps(doc))
    _refuses_or_loads(load_scenario, path)


PARAM_KEYS = "aov_deg range_min_m range_max_m particles iterations population mutation turn_radius_min_m"
PARAM_KEYS += " voxel_m altitude_min_m altitude_max_m camera_range_m top_k seed selector hazard_keep_out_m"
PARAM_KEYS += " loop_doubling_gain_pct"


@FUZZ
@given(doc=tables(["camera", "pso", "uav", "ga", "coverage", "perch", "filters"], PARAM_KEYS.split()))
def test_random_parameter_files(tmp_path, doc):
    path = tmp_path / "p.toml"
    path.write_text(tomli_w.dumps(doc))
    _refuses_or_loads(lambda p: coverage_params(p, None), path)
    _refuses_or_loads(lambda p: load_params(PerchParams, p, table="perch"), path)
    _refuses_or_loads(lambda p: load_params(FilterParams, p, table="filters"), path)


PROCEDURE_KEYS = "poi poi_local foi_local home scan_height_m zone_tolerance_m recheck_heights_m on_abort"
PROCEDURE_KEYS += " min_battery_pct voxel_m alpha_m inclination_max_deg r_pa_min camera_range_m"


@FUZZ
@given(
    doc=tables(
        ["target", "vehicle", "procedure", "perch", "filters", "contour", "landing", "zone", "match"],
        PROCEDURE_KEYS.split(),
    ),
    with_map=st.booleans(),
)
def test_random_procedures(tmp_path, doc, with_map):
    """Loaded and then asked for its target and home on the real map, as ``vantage run`` does."""
    path = tmp_path / "proc.toml"
    path.write_text(tomli_w.dumps({"map": SINGAPORE, **doc} if with_map else doc))

    def load(p):
        spec = load_procedure(p)
        city = CITY
        spec.target(city)
        spec.home_map_m(city, default_xy=(0.0, 0.0))

    _refuses_or_loads(load, path)


CITY = load_city(SINGAPORE)

geo = st.recursive(
    st.floats(allow_nan=False, allow_infinity=False, min_value=-400, max_value=400)
    | st.none()
    | st.text(max_size=3),
    lambda inner: st.lists(inner, max_size=5),
    max_leaves=24,
)
feature = st.fixed_dictionaries(
    {
        "type": st.just("Feature"),
        "properties": st.dictionaries(
            st.sampled_from(["height", "min_height", "building:levels", "id"]), scalars, max_size=3
        )
        | st.none(),
        "geometry": st.fixed_dictionaries(
            {"type": st.sampled_from(["Polygon", "MultiPolygon", "Point", "X"]), "coordinates": geo}
        )
        | st.none(),
    }
)


@FUZZ
@given(
    features=st.lists(feature, max_size=4),
    crs=st.none() | st.sampled_from(["EPSG:28992", "urn:ogc:def:crs:OGC:1.3:CRS84", "nonsense"]),
)
def test_random_geojson(tmp_path, features, crs):
    doc = {"type": "FeatureCollection", "features": features}
    if crs:
        doc["crs"] = {"type": "name", "properties": {"name": crs}}
    path = tmp_path / "m.geojson"
    path.write_text(json.dumps(doc, default=lambda o: None).replace("NaN", "0"))
    _refuses_or_loads(load_city, path)


@FUZZ
@given(data=st.binary(max_size=300), suffix=st.sampled_from([".geojson", ".city.json", ".osm", ".osm.pbf"]))
def test_random_bytes_as_a_map(tmp_path, data, suffix):
    path = tmp_path / f"m{suffix}"
    path.write_bytes(data)
    _refuses_or_loads(load_city, path)
