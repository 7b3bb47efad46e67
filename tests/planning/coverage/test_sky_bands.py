"""Skies cast and freed in bands of tiles within a budget (``sky_bands``)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planning.coverage.sky_bands import sky_bands


def _grid(rows: int, cols: int, reach: int) -> list[list[int]]:
    """The sources of a row-major grid's tiles: every tile within ``reach`` rows and columns."""
    return [
        [
            rr * cols + cc
            for rr in range(max(r - reach, 0), min(r + reach + 1, rows))
            for cc in range(max(c - reach, 0), min(c + reach + 1, cols))
        ]
        for r in range(rows)
        for c in range(cols)
    ]


def _replay(sources, sizes, bands):
    """Run the bands as the engine does; every view finds its window's skies cast and not
    yet freed; answers the most bytes held while views ran."""
    live, cast, freed, viewed, peak = set(), set(), set(), [], 0
    for b in bands:
        assert not set(b.cast) & cast, "a sky cast twice"
        live |= set(b.cast)
        cast |= set(b.cast)
        for t in b.views:
            assert set(sources[t]) <= live, f"tile {t}'s window borrows a sky not held"
        viewed += b.views
        held = sum(sizes[u] for u in live)
        assert held == b.live_bytes
        peak = max(peak, held)
        assert set(b.free) <= live
        for u in b.free:
            assert all(u not in sources[t] for t in range(len(sources)) if t not in viewed), "freed too soon"
        live -= set(b.free)
        freed |= set(b.free)
    assert viewed == list(range(len(sources)))
    assert cast == freed == set(range(len(sources))), "every sky is cast once and freed once"
    return peak


def test_everything_in_one_band_when_the_skies_fit():
    sources = _grid(4, 5, 2)
    (band,) = sky_bands(sources, [100] * 20, 10_000)
    assert band.views == tuple(range(20)) and band.cast == tuple(range(20)) and band.live_bytes == 2_000


def test_a_city_larger_than_the_budget_holds_a_band_of_rows_at_a_time():
    # the CBD's shape: 22 rows of 21 tiles, windows reaching 2 rows and columns
    rows, cols = 22, 21
    sources = _grid(rows, cols, 2)
    sizes = [1_000] * (rows * cols)
    budget = 6 * cols * 1_000  # six rows of skies
    bands = sky_bands(sources, sizes, budget)
    peak = _replay(sources, sizes, bands)
    assert len(bands) > 5
    assert peak <= budget < sum(sizes) / 3


@settings(max_examples=80, deadline=None)
@given(
    rows=st.integers(1, 6),
    cols=st.integers(1, 6),
    reach=st.integers(0, 2),
    seed=st.integers(0, 2**32 - 1),
    budget=st.integers(1, 40_000),
)
def test_any_grid_and_budget_every_window_finds_its_skies(rows, cols, reach, seed, budget):
    sources = _grid(rows, cols, reach)
    sizes = np.random.default_rng(seed).integers(1, 2_000, rows * cols).tolist()
    bands = sky_bands(sources, sizes, budget)
    _replay(sources, sizes, bands)
    for b in bands:  # within the budget, unless one tile's window alone is larger
        assert b.live_bytes <= budget or len(b.views) == 1


@pytest.mark.parametrize("budget", [1, 10**12])
def test_no_tiles_no_bands(budget):
    assert sky_bands([], [], budget) == []
