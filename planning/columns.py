"""Per-column minimum, maximum and row length of (N, k) arrays with a few columns.

numpy's reductions along axis 0 of such arrays take a slow path: 1.1 ms for the minimum
of a 30,000 x 3 cloud against 74 us column by column, and ``np.linalg.norm(a, axis=1)``
0.7 ms (numpy 2.4). The landing check and the coverage check make thousands of these,
so their hot paths use these instead; the values are the same to the bit.
"""

from __future__ import annotations

import numpy as np


def column_min(a: np.ndarray) -> np.ndarray:
    return np.array([a[:, k].min() for k in range(a.shape[1])])


def column_max(a: np.ndarray) -> np.ndarray:
    return np.array([a[:, k].max() for k in range(a.shape[1])])


def row_norm(a: np.ndarray) -> np.ndarray:
    """Euclidean length of each row of an (N, k) array, as ``np.linalg.norm(a, axis=1)``:
    the squares summed left to right, as numpy sums rows this short."""
    total = a[:, 0] * a[:, 0]
    for k in range(1, a.shape[1]):
        total = total + a[:, k] * a[:, k]
    return np.sqrt(total)
