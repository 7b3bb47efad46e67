"""OpenCV's triangulation, read back as indices, is scipy's (Qhull's) Delaunay."""

import numpy as np
from scipy.spatial import Delaunay

from perception.delaunay import delaunay_triangles


def _small(xy: np.ndarray, tri: np.ndarray, radius_m: float) -> set[tuple[int, ...]]:
    """The triangles whose circumradius is under ``radius_m``, as sorted index triples."""
    a, b, c = xy[tri[:, 0]], xy[tri[:, 1]], xy[tri[:, 2]]
    la, lb, lc = (np.linalg.norm(u - v, axis=1) for u, v in ((b, c), (a, c), (a, b)))
    cross = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    small = la * lb * lc / (2 * cross) < radius_m
    return {tuple(sorted(t)) for t in tri[small].tolist()}


def test_the_same_triangles_as_qhull_under_the_alpha_shapes_radius():
    """Near the convex hull OpenCV's virtual vertices replace Qhull's slivers, whose
    circumcircles are huge; every triangle an alpha shape can keep is the same. Far from
    the origin too (EPSG:28992-sized numbers), where Qhull itself, squaring them, is not."""
    xy = np.random.default_rng(8).uniform(0, 30, (2_000, 2))
    qhull = Delaunay(xy).simplices
    for offset in ([0.0, 0.0], [85_000.0, 447_000.0]):
        ours = delaunay_triangles(xy + offset)
        for radius_m in (0.5, 2.0, 5.0):
            kept = _small(xy, qhull, radius_m)
            assert len(kept) > 1000 and _small(xy, ours, radius_m) == kept
        assert abs(len(ours) - len(qhull)) < 0.01 * len(qhull)


def test_too_few_or_collinear_points_have_no_triangles():
    assert delaunay_triangles(np.zeros((2, 2))).shape == (0, 3)
    line = np.column_stack([np.arange(10.0), 2 * np.arange(10.0)])
    assert len(delaunay_triangles(line)) == 0


def test_a_square_with_its_centre_gives_four_triangles_around_the_centre():
    xy = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.0]])
    tri = delaunay_triangles(xy)
    assert len(tri) == 4 and all(4 in t for t in tri.tolist())
