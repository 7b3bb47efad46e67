"""CityJSON: footprints and heights from LoD1 solids, on a hand-made file and on the bundled
3dfier model of the Delft block (the same BGT footprints, lifted to roof heights)."""

import json

import numpy as np
import pytest
import shapely

from planning.city import load_city
from planning.errors import InputError
from tests.conftest import DATA


def _box_solid(x0, y0, size, z0, z1, first):
    """Vertex list and a Solid (bottom, top, four walls) of an axis-aligned box."""
    v = [[x0, y0, z0], [x0 + size, y0, z0], [x0 + size, y0 + size, z0], [x0, y0 + size, z0]]
    v += [[x, y, z1] for x, y, _ in v]
    i = [first + k for k in range(8)]
    faces = [[[i[0], i[3], i[2], i[1]]], [[i[4], i[5], i[6], i[7]]]]
    faces += [[[i[k], i[(k + 1) % 4], i[(k + 1) % 4 + 4], i[k + 4]]] for k in range(4)]
    return v, {"type": "Solid", "lod": 1, "boundaries": [faces]}


def _write(tmp_path, doc, name="block.city.json"):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


@pytest.fixture
def two_boxes(tmp_path):
    # quantized vertices, as CityJSON stores them: 1 unit = 1 mm, offset to RD New
    v1, s1 = _box_solid(0, 0, 10_000, 500, 12_500, 0)
    v2, s2 = _box_solid(10_000, 0, 6_000, 500, 7_000, 8)
    doc = {
        "type": "CityJSON",
        "version": "1.1",
        "transform": {"scale": [0.001, 0.001, 0.001], "translate": [85000.0, 447500.0, 0.0]},
        "metadata": {"referenceSystem": "https://www.opengis.net/def/crs/EPSG/0/7415"},
        "CityObjects": {
            "tall": {"type": "Building", "attributes": {"name": "tall"}, "geometry": [s1]},
            "low": {"type": "Building", "geometry": [s2]},
            "tree": {"type": "SolitaryVegetationObject", "geometry": [s2]},
        },
        "vertices": v1 + v2,
    }
    return _write(tmp_path, doc)


def test_lod1_boxes_give_footprints_and_heights(two_boxes):
    city = load_city(two_boxes)
    assert len(city.buildings) == 2  # the tree is not a building
    by_id = {b.id: b for b in city.buildings}
    assert by_id["tall"].top_m == pytest.approx(12.5) and by_id["tall"].base_m == pytest.approx(0.5)
    assert by_id["low"].top_m == pytest.approx(7.0)
    assert by_id["tall"].footprint.area == pytest.approx(100.0, rel=1e-3)
    assert by_id["low"].footprint.area == pytest.approx(36.0, rel=1e-3)
    # side by side in the local frame: centres 8 m apart east-west, 2 m north-south
    ca, cb = by_id["tall"].footprint.centroid, by_id["low"].footprint.centroid
    assert np.hypot(cb.x - ca.x, cb.y - ca.y) == pytest.approx(np.hypot(8.0, 2.0), abs=0.02)
    assert city.report.source_crs == "EPSG:28992"  # the plan part of RD New + NAP


def test_bad_cityjson_is_named(tmp_path, two_boxes):
    with pytest.raises(InputError, match="not a CityJSON"):
        load_city(_write(tmp_path, {"type": "FeatureCollection", "features": []}, "x.city.json"))
    doc = json.loads(two_boxes.read_text())
    doc["metadata"] = {}
    with pytest.raises(InputError, match="no referenceSystem"):
        load_city(_write(tmp_path, doc, "nocrs.city.json"))
    doc["CityObjects"] = {"t": {"type": "PlantCover", "geometry": []}}
    with pytest.raises(InputError, match="no Building"):
        load_city(_write(tmp_path, doc, "none.city.json"), crs="EPSG:28992")
    bad = json.loads(two_boxes.read_text())
    del bad["transform"]["translate"]
    with pytest.raises(InputError, match="transform needs"):
        load_city(_write(tmp_path, bad, "transform.city.json"))
    bad = json.loads(two_boxes.read_text())
    bad["CityObjects"]["tall"]["geometry"][0]["boundaries"][0][0][0][0] = 999
    with pytest.raises(InputError, match="building tall: malformed geometry"):
        load_city(_write(tmp_path, bad, "index.city.json"))


def test_the_delft_model_lifts_the_bgt_footprints():
    model = load_city(DATA / "city3d" / "delft_3dfier_lod1.city.json")
    flat = load_city(DATA / "city3d" / "delft_bgt_buildings.geojson")
    assert len(model.buildings) == len(flat.buildings) == 160
    a = shapely.union_all([b.footprint for b in model.buildings])
    b = shapely.union_all([b.footprint for b in flat.buildings])
    assert a.symmetric_difference(b).area < 0.01 * b.area
    assert model.top_m.min() > 2.0 and model.top_m.max() < 14.5  # SOURCES.md: roofs 2.4-13.8 m NAP
    assert len(np.unique(np.round(model.top_m))) > 5  # real heights, not one default
