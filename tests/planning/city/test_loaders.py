import json

import numpy as np
import pytest

from planning.city import load_city
from planning.errors import InputError
from tests.conftest import DATA

LAT0, LON0 = 55.7200, 37.6200
D = 0.0001  # ~11 m north, ~6 m east


def _node(i, dlat, dlon):
    return f'<node id="{i}" version="1" lat="{LAT0 + dlat * D:.7f}" lon="{LON0 + dlon * D:.7f}"/>'


def _way(i, refs, tags):
    nds = "".join(f'<nd ref="{r}"/>' for r in refs)
    tg = "".join(f'<tag k="{k}" v="{v}"/>' for k, v in tags.items())
    return f'<way id="{i}" version="1">{nds}{tg}</way>'


@pytest.fixture
def small_osm(tmp_path):
    nodes, ways, n = [], [], 0

    def square(x0, y0, size, extra=()):
        nonlocal n
        ids = []
        for dx, dy in [(0, 0), (size, 0), (size, size), (0, size), *extra]:
            n += 1
            nodes.append(_node(n, y0 + dy, x0 + dx))
            ids.append(n)
        return [*ids, ids[0]]

    ways.append(_way(1, square(0, 0, 2), {"building": "yes", "height": "12"}))
    ways.append(_way(2, square(10, 0, 2), {"building": "yes", "building:levels": "4", "roof:height": "2"}))
    ways.append(_way(3, square(20, 0, 2), {"building": "yes"}))
    # outline with a raised part inside it: the part replaces the outline
    ways.append(_way(4, square(30, 0, 4), {"building": "yes", "height": "40"}))
    ways.append(_way(5, square(31, 1, 2), {"building:part": "yes", "height": "30", "min_height": "10"}))
    # a multipolygon with a courtyard
    outer, inner = square(0, 10, 6), square(2, 12, 2)
    ways.append(_way(6, outer, {}))
    ways.append(_way(7, inner, {}))
    # a bow-tie (self-intersecting) footprint is repaired, not dropped
    bow = []
    for dx, dy in [(0, 0), (3, 3), (3, 0), (0, 3)]:
        n += 1
        nodes.append(_node(n, 20 + dy, 20 + dx))
        bow.append(n)
    ways.append(_way(8, [*bow, bow[0]], {"building": "yes", "height": "5"}))
    rel = (
        '<relation id="9" version="1"><member type="way" ref="6" role="outer"/>'
        '<member type="way" ref="7" role="inner"/><tag k="type" v="multipolygon"/>'
        '<tag k="building" v="yes"/><tag k="height" v="20"/></relation>'
    )
    path = tmp_path / "small.osm"
    path.write_text(
        '<?xml version="1.0"?><osm version="0.6">' + "".join(nodes) + "".join(ways) + rel + "</osm>"
    )
    return path


def test_small_osm_heights_parts_holes_and_repair(small_osm):
    city = load_city(small_osm)
    by_id = {b.id: b for b in city.buildings}
    assert by_id["w1"].top_m == 12 and by_id["w1"].height_source == "tag"
    assert by_id["w2"].top_m == 14 and by_id["w2"].height_source == "levels"
    assert by_id["w3"].height_source == "default"
    assert "w4" not in by_id, "the outline must be replaced by its part"
    assert by_id["w5"].is_part and (by_id["w5"].base_m, by_id["w5"].top_m) == (10, 30)
    courtyard = by_id["r9"]
    assert len(courtyard.footprint.interiors) == 1
    assert courtyard.footprint.area == pytest.approx((6 * 6 - 2 * 2) * 11.1 * 6.26, rel=0.02)
    bowtie = [b for b in city.buildings if b.id.startswith("w8")]
    assert len(bowtie) == 2 and city.report.repaired == 1
    r = city.report
    assert (r.heights_from_tags, r.heights_from_levels, r.heights_default) == (5, 1, 1)
    assert r.outlines_replaced_by_parts == 1
    for b in city.buildings:  # exteriors counter-clockwise
        assert b.footprint.exterior.is_ccw


@pytest.mark.parametrize(
    ("name", "solids", "parts"),
    [("moscow_danilovsky.osm", 577, 55), ("helsinki_center.osm.pbf", 515, 126)],
)
def test_real_osm_extracts(name, solids, parts):
    city = load_city(DATA / "osm" / name)
    assert len(city) == solids and city.report.parts == parts
    assert np.all(city.top_m > city.base_m)


def test_singapore_geojson_parts_replace_their_shells(singapore):
    r = singapore.report
    assert r.features_read == 2018
    assert r.outlines_replaced_by_parts >= 201
    assert r.parts == 579 and r.buildings == 1222
    assert r.dropped == {"height not above base (min_height >= height)": 14}
    mbs = [b for b in singapore.buildings if b.name == "Marina Bay Sands Tower 1"]
    assert mbs and max(b.top_m for b in mbs) == pytest.approx(193, abs=1)


def test_geojson_with_declared_projected_crs(tmp_path):
    doc = {
        "type": "FeatureCollection",
        "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::28992"}},
        "features": [
            {
                "type": "Feature",
                "properties": {"height": 9.5},
                "geometry": {
                    "type": "Polygon",
                    "coordinates": [[[85000, 447000], [85010, 447000], [85010, 447020], [85000, 447020]]],
                },
            }
        ],
    }
    path = tmp_path / "rd.geojson"
    path.write_text(json.dumps(doc))
    city = load_city(path)
    assert city.buildings[0].footprint.area == pytest.approx(200, rel=1e-3)
    assert 51.9 < city.frame.origin_lat_deg < 52.1
    # a --map-crs left over from another map does not move it 5,000 km; it is named
    ignored = load_city(path, crs="EPSG:3857")
    assert ignored.frame == city.frame and ignored.report.source_crs == "urn:ogc:def:crs:EPSG::28992"
    assert ignored.report.warnings == [
        f"{path}: the file declares urn:ogc:def:crs:EPSG::28992; --map-crs EPSG:3857 ignored"
        " (--force-map-crs to override)"
    ]
    assert load_city(path, crs="EPSG:28992").report.warnings == []  # the same CRS by another name
    forced = load_city(path, crs="EPSG:3857", force_crs=True)
    assert abs(forced.frame.origin_lat_deg - city.frame.origin_lat_deg) > 40
    assert "forced" in forced.report.warnings[0]
    with pytest.raises(InputError, match="unknown --map-crs 'EPSG:99999'"):
        load_city(path, crs="EPSG:99999")


@pytest.mark.parametrize(
    ("content", "suffix", "message"),
    [
        ("not json", ".geojson", "not valid JSON"),
        ('{"type": "FeatureCollection"}', ".geojson", "FeatureCollection"),
        ("<osm><node", ".osm", "not a readable OSM file|no buildings"),
        ("x", ".shp", "unknown map format"),
        ("[" * 100_000 + "]" * 100_000, ".geojson", "nested too deeply"),
        ('{"type": "FeatureCollection", "features": [NaN]}', ".geojson", "NaN is not a JSON number"),
        ('{"type": "CityJSON", "x": Infinity}', ".city.json", "Infinity is not a JSON number"),
    ],
)
def test_malformed_maps_are_clear_errors(tmp_path, content, suffix, message):
    path = tmp_path / f"bad{suffix}"
    path.write_text(content)
    with pytest.raises(InputError, match=message):
        load_city(path)


def test_projected_geojson_without_crs_asks_for_one(tmp_path):
    doc = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "properties": {},
                "geometry": {
                    "type": "Polygon",
                    "coordinates": [[[85000, 447000], [85010, 447000], [85010, 447020]]],
                },
            }
        ],
    }
    path = tmp_path / "nocrs.geojson"
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match="--map-crs"):
        load_city(path)
    assert len(load_city(path, crs="EPSG:28992")) == 1


def test_compressed_osm_xml(small_osm, tmp_path):
    import bz2

    packed = tmp_path / "small.osm.bz2"
    packed.write_bytes(bz2.compress(small_osm.read_bytes()))
    assert {b.id for b in load_city(packed).buildings} == {b.id for b in load_city(small_osm).buildings}
