"""The map predicts whether a scan from a hover spot will localize."""

from __future__ import annotations

import numpy as np

from perception.localizability import predict_localization, predicted_outline
from tests.planning.synthetic import box_building, city_of


def test_a_corner_between_two_roofs_localizes_a_long_straight_edge_does_not():
    city = city_of([box_building(0, 0, 0, 120, 60, 10.0), box_building(1, 75, 40, 14, 10, 14.0, yaw_deg=20)])
    band = (3.0, 25.0)
    # over the big roof's north-east corner, next to the small tower: distinctive
    corner = predict_localization(city, (57.0, 27.0, 25.0), band)
    assert corner.accepted, corner.reason
    # over the middle of its 120 m south edge: the cone sees one straight wall
    edge = predict_localization(city, (0.0, -28.0, 25.0), band)
    assert not edge.accepted
    assert "does not pin" in edge.reason or "weakest direction" in edge.reason


def test_the_predicted_outline_is_what_the_nadir_cone_reaches():
    city = city_of([box_building(0, 0, 0, 120, 60, 10.0)])
    seen = predicted_outline(city, (0.0, -28.0, 25.0), (3.0, 25.0))
    # 15 m above the roof, a 40 degree cone reaches 12.6 m: a 25 m stretch of the south wall
    assert len(seen) > 0 and np.allclose(seen.xy_m[:, 1], -30.0, atol=0.2)
    assert 23.0 < np.ptp(seen.xy_m[:, 0]) < 26.0
    assert np.allclose(seen.normal, [0.0, -1.0], atol=0.05)
