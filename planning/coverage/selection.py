"""Stage II, choosing the vantage set (sec. 2.6.2): which candidate views cover every
reachable surface point.

``set_cover`` is Vantage's selector (the thesis's future work, sec. 5.2): the exact
minimum-cost cover as an integer program on scipy's HiGHS (``scipy.optimize.milp``) when
it finishes within ``time_limit_s``, otherwise greedy (most newly covered per cost) and a
local search that drops redundant views. ``ga_cover`` is the thesis's GA: chromosomes are
covers; crossover pools two parents' views and thins the pool back to a cover in random
order; the replacement mutation swaps two views for one candidate imaging the union of
their effective coverage (the points only they cover); fitness is the closed tour's
length, or with hazards its exposure.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import csr_matrix


def _drop_redundant(chosen: list[int], cover: np.ndarray, order: np.ndarray) -> list[int]:
    """Remove views, in ``order``, whose points the others still cover."""
    keep = list(chosen)
    counts = cover[:, keep].sum(axis=1)
    for j in order:
        if j in keep:
            col = cover[:, j]
            if (counts[col] >= 2).all():
                keep.remove(j)
                counts = counts - col
    return keep


def greedy_cover(cover: np.ndarray, cost: np.ndarray, rng=None) -> list[int]:
    need = cover.any(axis=1)
    covered = ~need
    chosen: list[int] = []
    while not covered.all():
        gain = cover[~covered].sum(axis=0) / cost
        if rng is not None:
            gain = gain * rng.uniform(0.8, 1.0, len(gain))
        j = int(np.argmax(gain))
        chosen.append(j)
        covered |= cover[:, j]
    order = np.argsort(-cost[chosen]) if rng is None else rng.permutation(len(chosen))
    return _drop_redundant(chosen, cover, np.asarray(chosen)[order])


def set_cover(
    cover: np.ndarray, cost: np.ndarray | None = None, time_limit_s: float = 5.0
) -> tuple[list[int], str]:
    """(chosen columns, how) covering every row that any column covers. ``cover`` is (points, views)."""
    n_views = cover.shape[1]
    cost = np.ones(n_views) if cost is None else np.asarray(cost, float)
    rows = cover.any(axis=1)
    a = csr_matrix(cover[rows].astype(float))
    res = milp(
        cost,
        constraints=LinearConstraint(a, lb=np.ones(a.shape[0]), ub=np.inf),
        integrality=np.ones(n_views),
        bounds=Bounds(0, 1),
        options={"time_limit": time_limit_s, "disp": False},
    )
    if res.status == 0 and res.x is not None:
        return [int(j) for j in np.flatnonzero(res.x > 0.5)], "ilp (optimal)"
    greedy = greedy_cover(cover, cost)
    if res.x is not None and (cover[:, res.x > 0.5].any(axis=1) >= rows).all():
        ilp = [int(j) for j in np.flatnonzero(res.x > 0.5)]
        if cost[ilp].sum() < cost[greedy].sum():
            return ilp, "ilp (time limit, best found)"
    return greedy, "greedy + redundancy removal"


def ga_cover(
    cover: np.ndarray,
    fitness: Callable[[list[int]], float],
    offspring: int,
    mutation: float,
    population: int,
    rng: np.random.Generator,
) -> tuple[list[int], list[float]]:
    """(best cover, best fitness per generation); ``fitness`` is minimized."""
    cost = np.ones(cover.shape[1])
    pop = [greedy_cover(cover, cost, rng) for _ in range(population)]
    fit = [fitness(c) for c in pop]
    history = [min(fit)]
    made = 0
    while made < offspring:
        i, j = rng.choice(len(pop), 2, replace=False)
        pool = list(set(pop[i]) | set(pop[j]))
        child = _drop_redundant(pool, cover, rng.permutation(pool))
        if rng.random() < mutation and len(child) >= 2:
            child = _replace_two(child, cover, rng)
        made += 1
        f = fitness(child)
        worst = int(np.argmax(fit))
        if f < fit[worst]:
            pop[worst], fit[worst] = child, f
        history.append(min(fit))
    best = int(np.argmin(fit))
    return pop[best], history


def _replace_two(chosen: list[int], cover: np.ndarray, rng) -> list[int]:
    """Replacement mutation: two views out, one candidate imaging their effective coverage in."""
    counts = cover[:, chosen].sum(axis=1)
    a, b = rng.choice(len(chosen), 2, replace=False)
    ja, jb = chosen[a], chosen[b]
    effective = (cover[:, ja] | cover[:, jb]) & (counts - cover[:, ja] - cover[:, jb] <= 0)
    fits = np.flatnonzero(cover[effective].all(axis=0)) if effective.any() else np.array([], int)
    if not len(fits):
        return chosen
    k = int(rng.choice(fits))
    return [c for c in chosen if c not in (ja, jb)] + ([k] if k not in chosen else [])
