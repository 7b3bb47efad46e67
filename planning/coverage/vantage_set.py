"""Stages I and II for one set of surface points: candidate views by PSO, the vantage set
chosen from them, and its cameras levelled towards the cruise height.

The single-process planner runs it on the whole area; a tiled plan runs it per tile, on the
tile's points and its overlap (``must_cover`` says which points are the tile's own).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planning.coverage.altitude import level_views
from planning.coverage.camera import imaged, view_freedom
from planning.coverage.hazard import KeepOut, closeness, path_hazard
from planning.coverage.horizon import Horizon
from planning.coverage.params import CoverageParams, Selector
from planning.coverage.selection import ga_cover, set_cover
from planning.coverage.sequence import edge_costs, nearest_neighbour, tour_length
from planning.coverage.stage import Stage, StageRun
from planning.coverage.surface import SurfacePoints
from planning.coverage.view_search import View, ViewFitness, pso_view

SCORE_SAMPLE = 1500  # uncovered points a particle is scored on, at most


@dataclass(frozen=True)
class VantageSet:
    views: list[View]  # the chosen views, levelled
    candidates: int  # the views stage I found
    how: str  # how the set was chosen


def greedy_views(
    surface: SurfacePoints,
    horizon: Horizon,
    reach: np.ndarray,
    params: CoverageParams,
    rng: np.random.Generator,
    hazards: np.ndarray,
    cruise_m: float,
    keep_out: KeepOut | None = None,
    targets: np.ndarray | None = None,
) -> list[View]:
    """Stage I, greedy: PSO only for a still-uncovered point, hardest first (the fewest
    admissible directions), each view scored on what it newly covers - the thesis's
    optimizer, a fraction of its one-run-per-point. ``targets`` (bool) limits which points
    get a view of their own; every uncovered point counts towards a view's score."""
    cam, pso = params.camera, params.pso
    uncovered = reach.copy()
    own = np.ones(len(surface), bool) if targets is None else targets
    freedom = view_freedom(surface, horizon, cam)
    views, tried = [], ~own
    while (uncovered & ~tried).any():
        open_ = np.flatnonzero(uncovered & ~tried)
        target = int(open_[np.argmin(freedom[open_])])
        tried[target] = True
        score = np.flatnonzero(uncovered)
        if len(score) > SCORE_SAMPLE:  # rank particles on a random sample of what is left
            score = np.sort(rng.choice(score, SCORE_SAMPLE, replace=False))
            score = np.union1d(score, [target])
        fit = ViewFitness(
            surface, horizon, cam, None, score, altitude_m=cruise_m, avoid_m=hazards, keep_out=keep_out
        )
        radius = rng.uniform(cam.range_min_m, min(cam.range_max_m, pso.radius_max_m))
        v = pso_view(fit, target, radius, pso, rng)
        if v.fitness <= 0:
            continue
        views.append(v)
        seen = imaged(v.position_m[None], v.axis[None], surface, horizon, cam)[0]
        uncovered &= ~seen
    return views


def select_views(
    views: list[View],
    surface: SurfacePoints,
    horizon: Horizon,
    params: CoverageParams,
    rng: np.random.Generator,
    hazards: np.ndarray,
    must_cover: np.ndarray | None = None,
) -> tuple[list[int], str]:
    """Stage II: (indices into ``views``, how) covering every point of ``must_cover`` that
    some view images; with hazards a view costs more the closer it is to them."""
    pos = np.array([v.position_m for v in views])
    axes = np.array([v.axis for v in views])
    cover = imaged(pos, axes, surface, horizon, params.camera).T  # (points, views)
    if must_cover is not None:
        cover = cover[must_cover]
    cost = np.ones(len(views))
    if len(hazards):
        cost += np.array([closeness(p[None], hazards) for p in pos]) * 10.0
    if params.selector is Selector.SET_COVER:
        return set_cover(cover, cost)
    climb = params.uav.climb_max_deg

    def fitness(sel):
        if len(hazards):
            return float(sum(path_hazard(pos[[j]], hazards, params.hazard_fitness) for j in sel))
        c = edge_costs(pos[sel], 90.0 if len(sel) < 3 else climb)
        order = nearest_neighbour(c)
        return tour_length(np.where(np.isfinite(c), c, 1e6), order)

    g = params.ga
    chosen, _ = ga_cover(cover, fitness, g.offspring, g.mutation, g.population, rng)
    return chosen, "GA (thesis sec. 2.6.2)"


def find_vantage_set(
    surface: SurfacePoints,
    horizon: Horizon,
    reach: np.ndarray,
    params: CoverageParams,
    rng: np.random.Generator,
    hazards: np.ndarray,
    cruise_m: float,
    keep_out: KeepOut | None,
    run: StageRun,
    must_cover: np.ndarray | None = None,
) -> VantageSet:
    """Stages I and II timed in ``run``; an empty set when no view images anything."""
    with run.stage(Stage.VIEWS):
        views = greedy_views(surface, horizon, reach, params, rng, hazards, cruise_m, keep_out, must_cover)
    if not views:
        return VantageSet([], 0, "no view")
    with run.stage(Stage.SELECTION):
        chosen, how = select_views(views, surface, horizon, params, rng, hazards, must_cover)
    with run.stage(Stage.ALTITUDE):
        leveled, _ = level_views([views[j] for j in chosen], surface, horizon, params.camera, cruise_m)
    return VantageSet(leveled, len(views), how)
