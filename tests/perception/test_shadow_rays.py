"""Edges on a ray from the sensor are the scan's edge; a wall beside the sensor is not."""

import numpy as np

from perception.shadow_rays import on_shadow_rays


def _run(start, end, step=0.3, jitter=0.05, seed=0):
    """A chain of short edges from ``start`` to ``end`` with some lateral jitter, as an
    alpha shape traces a straight boundary through thinned points."""
    rng = np.random.default_rng(seed)
    a, b = np.asarray(start, float), np.asarray(end, float)
    n = int(np.ceil(np.linalg.norm(b - a) / step))
    pts = a + (b - a) * np.linspace(0, 1, n + 1)[:, None]
    normal = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
    pts[1:-1] += normal * rng.uniform(-jitter, jitter, (n - 1, 1))
    return np.stack([pts[:-1], pts[1:]], axis=1)


def test_a_sector_boundary_is_a_shadow_ray_and_walls_are_not():
    sensor = (10.0, -4.0)
    cut = _run((10.5, -3.0), (16.0, 7.5))  # from beside the sensor outwards, along a ray
    wall = _run((8.0, -14.0), (8.0, 10.0), seed=1)  # 2 m west of the sensor, 24 m long
    far = _run((-5.0, 8.0), (20.0, 8.0), seed=2)  # across the rays, 12 m out
    stub = _run((7.0, -1.0), (5.5, 0.5), seed=3)  # radial, but 2.1 m: too short to tell
    edges = np.concatenate([cut, wall, far, stub])
    shadow = on_shadow_rays(edges, sensor)
    parts = np.cumsum([0, len(cut), len(wall), len(far), len(stub)])
    assert shadow[parts[0] : parts[1]].mean() > 0.8
    assert not shadow[parts[1] : parts[4]].any()


def test_nothing_to_drop_in_a_scan_without_radial_runs():
    ring = np.concatenate([_run((0, 0), (20, 0)), _run((20, 0), (20, 15)), _run((20, 15), (0, 15))])
    assert not on_shadow_rays(ring, (10.0, 7.0)).any()
    assert not on_shadow_rays(ring[:1], (10.0, 7.0)).any()
