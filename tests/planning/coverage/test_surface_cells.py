"""The coverage check tests only the cells a camera's cone can reach, and finds the same."""

import numpy as np
import pytest

from planning.coverage.params import CameraParams
from planning.coverage.surface import SurfacePoints
from planning.coverage.surface_cells import SurfaceCells
from planning.coverage.verify import verified_coverage


class _OpenSky:
    """Every sight line clear: the cheap tests alone decide."""

    def clear(self, a, b):
        return np.ones(len(a), bool)


def _every_point(positions, axes, surface, cam):
    """The check as it was: every point's range, view angle and incidence for every photo."""
    out = np.zeros((len(positions), len(surface)), bool)
    for m, (c, a) in enumerate(zip(positions, axes, strict=True)):
        v = surface.xyz_m - c
        r = np.linalg.norm(v, axis=1)
        ok = (r >= cam.range_min_m) & (r <= cam.range_max_m)
        ok &= v @ a >= np.cos(np.radians(cam.aov_deg / 2)) * r
        ok &= -np.einsum("ij,ij->i", v, surface.normal) >= np.cos(np.radians(cam.incidence_max_deg)) * r
        out[m] = ok
    return out


def _surface(rng, n=6_000):
    xyz = np.column_stack([rng.uniform(-150, 150, n), rng.uniform(-150, 150, n), rng.uniform(0, 40, n)])
    normal = rng.normal(size=(n, 3))
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    return SurfacePoints(xyz, normal, np.zeros(n, int), np.full(n, -1))


@pytest.mark.parametrize("aov_deg, range_max_m", [(45.0, 300.0), (20.0, 60.0), (120.0, 90.0)])
def test_the_same_points_as_testing_every_point(aov_deg, range_max_m):
    rng = np.random.default_rng(11)
    surface = _surface(rng)
    cam = CameraParams(aov_deg=aov_deg, range_max_m=range_max_m)
    positions = np.column_stack(
        [rng.uniform(-200, 200, 60), rng.uniform(-200, 200, 60), rng.uniform(5, 120, 60)]
    )
    axes = rng.normal(size=(60, 3))
    axes[:, 2] = -np.abs(axes[:, 2])  # mostly down, some sideways
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    ours = verified_coverage(positions, axes, surface, _OpenSky(), cam)
    assert np.array_equal(ours, _every_point(positions, axes, surface, cam))
    assert 0 < ours.sum() < ours.size


def test_a_narrow_camera_tests_a_small_part_of_the_city():
    rng = np.random.default_rng(12)
    cells = SurfaceCells.of(_surface(rng, 20_000).xyz_m)
    near = cells.candidates(np.array([0.0, 0.0, 60.0]), np.array([0.0, 0.0, -1.0]), 10.0, 300.0)
    assert 0 < len(near) < 0.1 * 20_000
    assert np.all(np.diff(near) > 0)  # sorted, each once


def test_a_camera_inside_a_cell_sees_into_every_direction_of_it():
    xyz = np.array([[0.0, 0.0, 0.0], [4.0, 4.0, 0.0], [1.0, 1.0, 30.0]])
    cells = SurfaceCells.of(xyz)
    # looking away from every point, from inside their cell's sphere: the cell is kept
    near = cells.candidates(np.array([2.0, 2.0, 10.0]), np.array([1.0, 0.0, 0.0]), 5.0, 100.0)
    assert set(near.tolist()) == {0, 1, 2}
