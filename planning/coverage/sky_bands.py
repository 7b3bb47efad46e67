"""The order a tiled plan casts and frees its skies in, so the object store holds a band
of the city's skies at a time, not all of them.

A point's sky at the default 3 deg is 14.4 KB. The whole Singapore CBD at 2 m is 2.2 M
points: 31.7 GB of skies, more than this 24 GiB machine holds, while a tile's views need
only the skies of its window. So the tiles (row-major, as ``split_area`` numbers them) go
in runs: a run's skies are cast, its views found, and every sky no later tile's window
borrows is freed before the next run starts. A run grows while the skies it keeps alive
fit the budget; when everything fits, there is one run and the plan is what it was
before bands (every tile draws from its own random stream, so the vantage set is the same
whatever the runs).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SkyBand:
    cast: tuple[int, ...]  # tiles whose skies are cast before this band's views
    views: tuple[int, ...]  # tiles whose views are found in this band
    free: tuple[int, ...]  # tiles whose skies no later band borrows: freed after it
    live_bytes: int  # the skies held while this band's views run


def sky_bands(sources: list[list[int]], sky_bytes: list[int], budget_bytes: int) -> list[SkyBand]:
    """Runs of consecutive tiles: ``sources[t]`` the tiles whose skies tile ``t``'s window
    borrows (its own among them), ``sky_bytes[t]`` the size of tile ``t``'s skies. A run
    takes at least one tile, so a window larger than the budget still runs (alone); the
    bands' ``live_bytes`` say what was held."""
    n = len(sources)
    last_use = list(range(n))
    for t, src in enumerate(sources):
        for u in src:
            last_use[u] = max(last_use[u], t)
    bands, live, i = [], set(), 0
    while i < n:
        views: list[int] = []
        new: set[int] = set()
        held = sum(sky_bytes[u] for u in live)
        while i < n:
            need = set(sources[i]) - live - new
            extra = sum(sky_bytes[u] for u in need)
            if views and held + extra > budget_bytes:
                break
            views.append(i)
            new |= need
            held += extra
            i += 1
        kept = live | new
        free = sorted(u for u in kept if last_use[u] < i)
        bands.append(SkyBand(tuple(sorted(new)), tuple(views), tuple(free), held))
        live = kept - set(free)
    return bands
