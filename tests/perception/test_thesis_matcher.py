"""The thesis's moment-based matcher, on the case it was designed for: a template cut from
the map itself and turned. It must find the pose (the baseline is implemented as the
thesis describes), even though real scans defeat it (see benchmarks/landing_accuracy.py)."""

from __future__ import annotations

import numpy as np

from perception.contour import rasterize_edges
from perception.matching_thesis import match_thesis
from planning.city.raster import map_contours
from planning.geo import rotate_deg, wrap_deg
from tests.perception.test_matching import CITY


def test_thesis_matcher_recovers_a_template_cut_from_the_map():
    img, frame = map_contours(CITY, (-30, -30, 30, 30), 0.1)
    rows, cols = np.nonzero(img)
    pts = frame.to_metric(np.column_stack([cols, rows]))
    centre, yaw = np.array([3.0, 2.0]), 200.0
    cloud = rotate_deg(pts[np.hypot(*(pts - centre).T) < 15] - centre, -yaw)  # map = R(yaw) cloud + c
    template, tframe = rasterize_edges(np.stack([cloud, cloud + 0.01], axis=1), 0.1)
    window = (centre[0] - 18, centre[1] - 18, centre[0] + 18, centre[1] + 18)
    m = match_thesis(template, tframe, *map_contours(CITY, window, 0.1))
    assert m.accepted, m.reason
    assert np.hypot(*(m.to_map(np.zeros((1, 2)))[0] - centre)) < 0.3
    assert abs(wrap_deg(m.yaw_deg - yaw)) < 1.5
