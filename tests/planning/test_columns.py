"""The per-column reductions give numpy's own values, to the bit."""

import numpy as np
import pytest

from planning.columns import column_max, column_min, row_norm


@pytest.mark.parametrize("dtype", [np.float64, np.int64, np.float32])
def test_column_extremes_match_numpy(dtype):
    a = (np.random.default_rng(3).normal(size=(5_000, 3)) * 100).astype(dtype)
    assert np.array_equal(column_min(a), a.min(axis=0)) and column_min(a).dtype == a.min(axis=0).dtype
    assert np.array_equal(column_max(a), a.max(axis=0)) and column_max(a).dtype == a.max(axis=0).dtype


@pytest.mark.parametrize("columns", [2, 3])
def test_row_norm_matches_linalg_norm(columns):
    a = np.random.default_rng(4).normal(size=(10_000, columns)) * 40
    assert np.array_equal(row_norm(a), np.linalg.norm(a, axis=1))


def test_empty_input_is_refused_as_numpy_refuses_it():
    with pytest.raises(ValueError):
        column_min(np.zeros((0, 2)))
