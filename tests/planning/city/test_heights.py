import math

import pytest
import shapely

from planning.city.heights import HeightRules, heights_from_tags, parse_length_m, roof_slope_deg


@pytest.mark.parametrize(
    ("text", "metres"),
    [("12", 12.0), ("12.5 m", 12.5), ("7,5", 7.5), ("40 ft", 12.192), ("12'6\"", 3.81), ("10'", 3.048)],
)
def test_lengths(text, metres):
    assert parse_length_m(text) == pytest.approx(metres)


@pytest.mark.parametrize("text", ["", "tall", "12 storeys", None, "nan"])
def test_unreadable_lengths(text):
    assert parse_length_m(text) is None


def test_height_order_of_trust():
    assert heights_from_tags({"height": "21", "building:levels": "3"}).top_m == 21
    h = heights_from_tags({"building:levels": "4", "roof:height": "2"})
    assert (h.top_m, h.source) == (14.0, "levels")
    h = heights_from_tags({"building": "yes"}, HeightRules(default_height_m=7.0))
    assert (h.top_m, h.source) == (7.0, "default")
    assert heights_from_tags({"height": "30", "min_height": "10"}).base_m == 10
    assert heights_from_tags({"building:levels": "8", "building:min_level": "2"}).base_m == 6


def test_roof_slopes():
    rect = shapely.box(0, 0, 20, 10)
    assert roof_slope_deg("flat", rect, 0, None) == 0
    assert roof_slope_deg("gabled", rect, 5, None) == pytest.approx(45.0)
    assert roof_slope_deg("skillion", rect, 10, None) == pytest.approx(45.0)
    assert roof_slope_deg("hipped", rect, 0, 30.0) == 30.0
    assert math.isnan(roof_slope_deg("gabled", rect, 0, None))


def test_terrain_bilinear_and_clamped():
    import numpy as np

    from planning.city.model import Terrain

    t = Terrain(np.array([[0.0, 10.0], [20.0, 30.0]]), cell_m=5.0, origin_m=(100.0, 200.0))
    assert t.height_at(100.0, 200.0) == 0.0
    assert t.height_at(102.5, 202.5) == pytest.approx(15.0)  # the centre of the cell
    assert t.height_at(110.0, 190.0) == pytest.approx(10.0)  # outside: the nearest edge
    assert Terrain(np.array([[7.0]]), cell_m=1.0).height_at(3.0, -2.0) == 7.0
