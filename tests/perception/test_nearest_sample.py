"""The table-lookup nearest sample agrees with a k-d tree to within two cells, and gates exactly."""

import numpy as np
from scipy.spatial import cKDTree

from perception.nearest_sample import NearestSample


def test_agrees_with_a_kd_tree_within_a_cell():
    rng = np.random.default_rng(3)
    # samples along a few walls, a cell apart, as the map's outline is
    t = np.arange(0, 20, 0.1)
    walls = [np.column_stack([t, np.zeros_like(t)]), np.column_stack([np.full_like(t, 20), t]),
             np.column_stack([t * 0.6 + 2, t * 0.8 + 3])]  # fmt: skip
    xy = np.concatenate(walls)
    lookup, tree = NearestSample(xy, 0.1, 2.5), cKDTree(xy)
    q = rng.uniform(-3, 23, (5000, 2))
    d, j = lookup.query(q, 2.0)
    d_ref, _ = tree.query(q, distance_upper_bound=2.0)
    found = np.isfinite(d)
    assert np.all(d[found] <= 2.0)  # the gate is exact
    assert np.allclose(d[found], np.hypot(*(q[found] - xy[j[found]]).T))
    assert np.all(d[found] <= d_ref[found] + 0.2)  # the nearest, or one at most two cells farther
    both = found & np.isfinite(d_ref)
    assert both.sum() > 0.95 * np.isfinite(d_ref).sum()  # and it misses almost nothing in reach
    assert np.all(j[~found] == len(xy))  # cKDTree's convention for "nothing"


def test_points_off_the_table_find_nothing():
    xy = np.array([[0.0, 0.0], [1.0, 0.0]])
    d, j = NearestSample(xy, 0.1, 1.0).query(np.array([[50.0, 50.0], [0.5, 0.05]]))
    assert np.isinf(d[0]) and j[0] == 2
    assert d[1] < 0.6 and j[1] in (0, 1)


def test_the_gate_alone_answers_as_the_query_does():
    """``within`` (ICP's question) finds what ``query`` finds within the gate, the same sample."""
    rng = np.random.default_rng(5)
    t = np.arange(0, 15, 0.1)
    xy = np.concatenate([np.column_stack([t, np.zeros_like(t)]), np.column_stack([np.full_like(t, 15), t])])
    lookup = NearestSample(xy, 0.1, 2.5)
    q = rng.uniform(-4, 19, (5000, 2))
    for gate in (0.3, 1.0, 2.0):
        d, j = lookup.query(q, gate)
        ok, jj = lookup.within(q, gate)
        assert np.array_equal(ok, np.isfinite(d))
        assert np.array_equal(jj[ok], j[ok]) and np.all(jj[~ok] == 0)
        assert 0 < ok.sum() < len(q)
        ok_xy, jj_xy = lookup.within_xy(q[:, 0].copy(), q[:, 1].copy(), gate)
        assert np.array_equal(ok_xy, ok) and np.array_equal(jj_xy, jj)


def test_a_point_just_outside_the_tables_low_corner_finds_nothing():
    """Cells are found by truncating, which floors only inside the table: a point less than
    a cell below its corner must still fall outside, not into the first cell."""
    xy = np.array([[0.0, 0.0], [0.1, 0.0]])
    lookup = NearestSample(xy, 0.1, 0.5)
    below = lookup.lo - 0.05  # half a cell below the table, in x and in y
    d, j = lookup.query(np.array([[below[0], 0.0], [0.0, below[1]], [below[0] + 0.1, 0.0]]), 10.0)
    assert np.isinf(d[0]) and np.isinf(d[1]) and j[0] == j[1] == len(xy)
    assert np.isfinite(d[2])  # half a cell inside, it is found
