"""The check's rehearsal: a cloud drawn from the map's own roofs, checked once, so the
first real check starts warm."""

from __future__ import annotations

import numpy as np

from perception.rehearsal import map_cloud, rehearse
from tests.perception.test_matching import CITY


def test_the_map_cloud_stands_on_the_roofs_and_the_ground():
    xyz = map_cloud(CITY, (0.0, 0.0), radius_m=10.0)
    tops = set(np.round(np.unique(xyz[:, 2]), 3))
    assert 0.0 in tops and 10.0 in tops  # building 0 (10 m) stands at the centre
    assert np.abs(xyz[:, :2]).max() <= 10.0


def test_a_rehearsal_runs_a_whole_check():
    assert rehearse(CITY, (0.0, 0.0)) > 0
