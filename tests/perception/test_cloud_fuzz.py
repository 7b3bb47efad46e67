"""Random bytes, and real clouds cut short, as every point-cloud format: a valid cloud or
one ``InputError``, never a traceback of another kind, never a hang."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from perception.cloud import PointCloud, read_cloud, write_cloud
from planning.errors import InputError

SUFFIXES = [".ply", ".pcd", ".las", ".laz", ".npz", ".xyz"]


def _reads_or_refuses(path) -> None:
    try:
        cloud = read_cloud(path)
    except InputError as exc:
        assert str(path) in str(exc)
        return
    assert np.isfinite(cloud.xyz).all() and len(cloud) >= 3


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=400), suffix=st.sampled_from(SUFFIXES))
def test_random_bytes_as_a_cloud(tmp_path, data, suffix):
    path = tmp_path / f"scan{suffix}"
    path.write_bytes(data)
    _reads_or_refuses(path)


@pytest.mark.parametrize("suffix", SUFFIXES)
def test_every_cut_of_a_real_cloud_is_read_whole_or_refused(tmp_path, suffix):
    xyz = np.random.default_rng(2).uniform(0, 20, (300, 3))
    whole = write_cloud(tmp_path / f"whole{suffix}", PointCloud(xyz)).read_bytes()
    for cut in np.linspace(0, len(whole) - 1, 25).astype(int):
        path = tmp_path / f"cut{suffix}"
        path.write_bytes(whole[:cut])
        try:
            cloud = read_cloud(path)
        except InputError:
            continue
        # what is read from a cut file is never padded: every point is one that was written
        assert len(cloud) <= 300
        assert np.isin(np.round(cloud.xyz[:, 0], 2), np.round(xyz[:, 0], 2)).all()
