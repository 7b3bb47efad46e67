"""Tiles with honest seams (no Ray here): every point owned by one tile, windows that
reach across the seams, skies cast once and borrowed, and a merge that keeps a seam
covered while dropping what both sides saw."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from planning.coverage.hazard import hazard_positions
from planning.coverage.horizon import Horizon, scene_mesh
from planning.coverage.params import CameraParams, CoverageParams
from planning.coverage.planner import cruise_altitude
from planning.coverage.scenario import load_scenario
from planning.coverage.stage import StageRun
from planning.coverage.surface import sample_surface
from planning.coverage.tiles import (
    TileVantage,
    merge_vantage,
    overlap_m,
    split_area,
    tile_jobs,
    tile_sky,
    tile_vantage,
)
from planning.coverage.vantage_set import VantageSet, find_vantage_set
from planning.coverage.view_search import View
from planning.errors import InputError
from planning.visibility import SightLines
from tests.conftest import DATA


@pytest.fixture(scope="module")
def city20():
    sc = load_scenario(DATA / "scenarios" / "thesis_20m.toml")
    surface = sample_surface(sc.city, sc.area, sc.interval_m)
    return sc, surface, SightLines(scene_mesh(sc.city))


def test_every_point_is_owned_by_exactly_one_tile_inside_its_square(city20):
    sc, surface, _ = city20
    grid = split_area(sc.area, surface, 7.0, 5.0)
    assert len(grid.tiles) >= 9
    assert (grid.owner >= 0).all()
    owned = np.concatenate([grid.own(t) for t in grid.tiles])
    assert sorted(owned) == list(range(len(surface)))
    for t in grid.tiles:
        x0, y0, x1, y1 = t.bounds_m
        xy = surface.xyz_m[grid.own(t), :2]
        assert len(xy), f"{t.name} owns nothing and should have been left out"
        # the last row and column also take the points on the area's far edge
        assert (xy[:, 0] >= x0 - 1e-9).all() and (xy[:, 1] >= y0 - 1e-9).all()
        assert (xy[:, 0] <= x1 + 1e-9).all() and (xy[:, 1] <= y1 + 1e-9).all()
    with pytest.raises(InputError, match="tile size"):
        split_area(sc.area, surface, 0.0, 5.0)


def test_the_overlap_is_how_far_a_camera_stands_off_at_the_cruise_height():
    cam = CameraParams()  # alpha_max 50 deg, range up to 300 m
    assert overlap_m(60.0, 10.0, cam) == pytest.approx(50.0 * math.tan(math.radians(50.0)))
    assert overlap_m(1000.0, 0.0, cam) == cam.range_max_m  # never beyond what the camera reaches
    assert overlap_m(5.0, 10.0, cam) == 0.0


def test_a_window_holds_its_own_points_first_and_borrows_the_rest_from_their_owners(city20):
    sc, surface, _ = city20
    grid = split_area(sc.area, surface, 7.0, 4.0)
    jobs = tile_jobs(grid, surface, 20.0, CoverageParams(), np.zeros((0, 3)), None)
    for job in jobs:
        own = grid.own(job.tile)
        assert job.own == len(own) and (job.window[: job.own] == own).all()
        assert len(set(job.window.tolist())) == len(job.window)  # no point twice
        x0, y0, x1, y1 = job.tile.bounds_m
        xy = surface.xyz_m[:, :2]
        near = (xy[:, 0] >= x0 - 4) & (xy[:, 0] < x1 + 4) & (xy[:, 1] >= y0 - 4) & (xy[:, 1] < y1 + 4)
        assert set(job.window.tolist()) == set(own.tolist()) | set(np.flatnonzero(near).tolist())
        # each borrowed sky is an index into the owner's own points, in window order
        rebuilt = np.concatenate([grid.own(grid.tiles[u])[local] for u, local in job.sources])
        assert (rebuilt == job.window).all()
    assert any(len(j.window) > j.own for j in jobs), "no window crossed a seam"


def test_borrowed_skies_are_the_skies_the_whole_area_would_cast(city20):
    sc, surface, sight = city20
    step = CoverageParams().horizon_step_deg
    whole = Horizon(surface.xyz_m, surface.normal, sight, step)
    grid = split_area(sc.area, surface, 7.0, 4.0)
    skies = [tile_sky(sight, surface.subset(grid.own(t)), step) for t in grid.tiles]
    jobs = tile_jobs(grid, surface, 20.0, CoverageParams(), np.zeros((0, 3)), None)
    job = max(jobs, key=lambda j: len(j.window))
    sky = np.concatenate([skies[u][local] for u, local in job.sources])
    assert np.array_equal(sky, whole.t_hit[job.window])


def test_one_tile_over_the_whole_area_finds_the_single_process_vantage_set(city20):
    sc, surface, sight = city20
    params = CoverageParams()
    cruise = cruise_altitude(sc.city, sc.area, params)
    hazards = hazard_positions(sc.city)
    grid = split_area(sc.area, surface, 1000.0, 0.0)
    (job,) = tile_jobs(grid, surface, cruise, params, hazards, None)
    assert (job.window == np.arange(len(surface))).all()
    got = tile_vantage(job, surface, tile_sky(sight, surface, params.horizon_step_deg))
    horizon = Horizon(surface.xyz_m, surface.normal, sight, params.horizon_step_deg)
    from planning.coverage.camera import reachable

    reach = reachable(surface, horizon, params.camera)
    rng = np.random.default_rng([params.seed, 0])
    want = find_vantage_set(surface, horizon, reach, params, rng, hazards, cruise, None, StageRun())
    assert (got.reach == reach).all()
    assert [v.target for v in got.found.views] == [v.target for v in want.views]
    assert np.allclose([v.position_m for v in got.found.views], [v.position_m for v in want.views])
    covered = np.zeros(len(surface), bool)
    for c in got.covers:
        covered[c] = True
    assert covered[reach].all(), "the tile's set leaves a reachable point of its own uncovered"


def _view(target: int) -> View:
    down = np.array([0.0, 0.0, -1.0])
    return View(target, 20.0, 0.1, 0.2, 1.0, np.array([float(target), 0.0, 30.0]), down, 1)


def _answer(index: int, covers: list[list[int]]) -> TileVantage:
    from planning.coverage.tiles import Tile

    views = [_view(10 * index + k) for k in range(len(covers))]
    return TileVantage(
        Tile(index, 0, index, (0, 0, 1, 1)),
        VantageSet(views, len(views), "ilp (optimal)"),
        [np.array(c) for c in covers],
        np.ones(1, bool),
        {},
        1,
    )


def test_the_merge_drops_what_both_sides_of_a_seam_saw_and_keeps_the_seam_covered():
    # tile 0 covers 0..5, tile 1 covers 4..9; at the seam (4, 5) both have a view: one goes
    left = _answer(0, [[0, 1, 2], [3, 4, 5]])
    right = _answer(1, [[4, 5], [5, 6, 7], [8, 9]])
    merged, dropped = merge_vantage([left, right], 10)
    assert dropped == 1
    kept = {v.target for v in merged.views}
    assert 10 not in kept  # the right tile's [4, 5]: all of it seen by the left's and its own [5, 6, 7]
    covered = np.zeros(10, bool)
    for r in (left, right):
        for v, c in zip(r.found.views, r.covers, strict=True):
            if v.target in kept:
                covered[c] = True
    assert covered.all()
    assert merged.candidates == 5 and "ilp" in merged.how


def test_the_merge_never_drops_both_of_two_views_that_see_the_same_points():
    merged, dropped = merge_vantage([_answer(0, [[1, 2]]), _answer(1, [[1, 2]])], 3)
    assert dropped == 1 and len(merged.views) == 1


def test_a_tile_whose_points_no_camera_can_image_answers_an_empty_set(city20):
    sc, surface, sight = city20
    params = CoverageParams()
    grid = split_area(sc.area, surface, 1000.0, 0.0)
    (job,) = tile_jobs(grid, surface, 20.0, params, np.zeros((0, 3)), None)
    blind = np.zeros_like(tile_sky(sight, surface, params.horizon_step_deg))  # every sky blocked at 0 m
    got = tile_vantage(job, surface, blind)
    assert not got.found.views and not got.reach.any()
    merged, _ = merge_vantage([got], len(surface))
    assert merged.views == []


def test_split_area_leaves_out_squares_that_own_no_point():
    from planning.coverage.surface import SurfacePoints

    pts = np.array([[1.0, 1.0, 0.0], [29.0, 29.0, 0.0]])
    s = SurfacePoints(pts, np.tile([0.0, 0.0, 1.0], (2, 1)), np.zeros(2, int), np.full(2, -1))
    grid = split_area(shapely.box(0, 0, 30, 30), s, 10.0, 0.0)
    assert [(t.row, t.col) for t in grid.tiles] == [(0, 0), (2, 2)]
    assert grid.owner.tolist() == [0, 1]
