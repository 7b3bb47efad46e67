"""Stage II (sec. 2.6): vantage-set selection, sequencing, loops within limits, and the
independent coverage check; the planner end to end on the thesis's 20 m city."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely

from planning.coverage.hazard import closeness, exposure
from planning.coverage.horizon import scene_mesh
from planning.coverage.params import CameraParams, UavParams
from planning.coverage.path import check_loop, fly_loops
from planning.coverage.planner import plan_coverage
from planning.coverage.scenario import load_scenario
from planning.coverage.selection import ga_cover, greedy_cover, set_cover
from planning.coverage.sequence import branch_and_bound_tour, edge_costs, ortools_tours, tour_length
from planning.coverage.surface import sample_surface
from planning.coverage.verify import verified_coverage
from planning.errors import InputError
from planning.visibility import SightLines
from tests.conftest import DATA
from tests.planning.synthetic import box_building, city_of

UAV = UavParams()


def _random_cover(seed, points=40, views=25):
    rng = np.random.default_rng(seed)
    cover = rng.random((points, views)) < 0.15
    cover[np.arange(points), rng.integers(views, size=points)] = True  # every point coverable
    return cover


@pytest.mark.parametrize("seed", range(5))
def test_ilp_cover_is_a_cover_and_never_worse_than_greedy(seed):
    cover = _random_cover(seed)
    ilp, how = set_cover(cover)
    greedy = greedy_cover(cover, np.ones(cover.shape[1]))
    assert how == "ilp (optimal)"
    for chosen in (ilp, greedy):
        assert cover[:, chosen].any(axis=1).all()
    assert len(ilp) <= len(greedy)
    ga, history = ga_cover(cover, len, 200, 0.1, 20, np.random.default_rng(seed))
    assert cover[:, ga].any(axis=1).all() and len(ga) >= len(ilp)
    assert history[-1] <= history[0]


def test_fig_2_16_one_camera_covers_the_small_case_and_the_hazard_picks_the_far_one():
    """The 4 m case: each PSO camera sees all four points, so the vantage set is one camera;
    with the hazard at (1, 1) the cheapest is the one farthest from it."""
    rng = np.random.default_rng(0)
    positions = np.column_stack([rng.uniform(-20, 24, 6), rng.uniform(-20, 24, 6), rng.uniform(15, 40, 6)])
    cover = np.ones((4, 6), bool)
    chosen, _ = set_cover(cover)
    assert len(chosen) == 1
    hazard = np.array([[1.0, 1.0, 0.0]])
    cost = 1 + 10 * np.array([closeness(p[None], hazard) for p in positions])
    chosen, _ = set_cover(cover, cost)
    assert chosen == [int(np.argmax(np.linalg.norm(positions - hazard, axis=1)))]


@pytest.mark.parametrize("seed", range(3))
def test_ortools_tour_agrees_with_branch_and_bound(seed):
    pts = np.random.default_rng(seed).uniform(-50, 50, (8, 3)) * np.array([1, 1, 0.05]) + [0, 0, 40]
    cost = edge_costs(pts, 30.0)
    exact, best = branch_and_bound_tour(cost)
    tour = ortools_tours(cost, 1, 1.0)[0]
    closed = tour_length(cost, tour)
    assert sorted(exact) == list(range(8)) and sorted(tour) == list(range(8))
    assert closed <= best * 1.01 + 1e-6 and best <= closed + 1e-6


def test_several_uavs_share_the_work_evenly():
    """Four blocks of 40 vantage points, 300 m apart: each UAV takes about one block. From
    the cheapest-arc start alone, OR-Tools' 2 s left two of four UAVs one point each."""
    from planning.coverage.sequence import plan_tours

    rng = np.random.default_rng(5)
    corners = np.array([[0, 0], [300, 0], [0, 300], [300, 300]], float)
    xy = np.concatenate([c + rng.uniform(-40, 40, (40, 2)) for c in corners])
    pts = np.column_stack([xy, np.full(len(xy), 60.0)])
    tours, _ = plan_tours(pts, 4, 30.0)
    cost = edge_costs(pts, 30.0)
    assert sorted(i for t in tours for i in t) == list(range(160))
    loops = [tour_length(cost, t) for t in tours]
    one_block = min(tour_length(cost, t) for t in ortools_tours(cost[:40, :40], 1, 1.0))
    assert min(len(t) for t in tours) >= 30, [len(t) for t in tours]
    assert max(loops) < 1.5 * one_block, (loops, one_block)


def test_the_searches_are_compared_as_the_loops_flown():
    """A closing leg past the climb limit makes a loop unflyable: it counts, at BIG."""
    from planning.coverage.sequence import BIG, _closed_lengths

    pts = np.array([[0, 0, 40.0], [100, 0, 40.0], [100, 5, 80.0]])
    cost = edge_costs(pts, 30.0)  # 2 -> 0 climbs 40 m over 100 m: allowed; 1 <-> 2 not
    assert _closed_lengths(cost, [[0, 1], [2]]) == (200.0, 200.0)
    longest, _ = _closed_lengths(cost, [[0, 1, 2]])
    assert longest >= BIG


def test_steep_edges_are_never_flown():
    # point 1 sits 20 m above point 0, 4 m off: a 78-degree climb between them
    pts = np.array([[0, 0, 40.0], [3, 3, 60.0], [60, 0, 45.0], [60, 60, 40.0], [0, 60, 42.0]])
    cost = edge_costs(pts, 30.0)
    assert np.isinf(cost[0, 1]) and np.isinf(cost[1, 0])
    tour, length = branch_and_bound_tour(cost)
    assert np.isfinite(length) and sorted(tour) == list(range(5))
    legs = {(tour[i], tour[(i + 1) % len(tour)]) for i in range(len(tour))}
    assert (0, 1) not in legs and (1, 0) not in legs


def _no_obstacles(samples):
    return samples[:, 2]


def test_limits_fail_on_deliberately_infeasible_loops():
    square = np.array([[0, 0, 40.0], [50, 0, 40.0], [50, 50, 40.0], [0, 50, 40.0]])
    dense = np.concatenate(
        [np.linspace(square[i], square[(i + 1) % 4], 50, endpoint=False) for i in range(4)]
    )
    assert any("turn radius" in v for v in check_loop(dense, UAV, _no_obstacles).violations)
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    circle = np.column_stack([40 * np.cos(t), 40 * np.sin(t), 40 + 30 * np.sin(3 * t)])
    assert any("climb" in v for v in check_loop(circle, UAV, _no_obstacles).violations)
    low = np.column_stack([40 * np.cos(t), 40 * np.sin(t), np.full(len(t), 3.0)])
    chk = check_loop(low, UAV, _no_obstacles)
    assert any("clearance" in v for v in chk.violations) and any("altitude" in v for v in chk.violations)
    # through a building
    city = city_of([box_building(0, 40, 0, 10, 10, 60.0)])
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    mesh = scene_mesh(city)
    scene.add_triangles(
        o3d.core.Tensor(mesh.vertices.astype(np.float32)), o3d.core.Tensor(mesh.triangles.astype(np.uint32))
    )
    level = np.column_stack([40 * np.cos(t), 40 * np.sin(t), np.full(len(t), 40.0)])
    chk = check_loop(
        level, UAV, lambda s: scene.compute_distance(o3d.core.Tensor(s.astype(np.float32))).numpy()
    )
    assert any("clearance" in v for v in chk.violations)
    # and the repair finds a flyable loop near the square's corners
    loops = fly_loops(square, UAV, _no_obstacles)
    assert loops and all(loop.check.ok for loop in loops)


def test_exposure_grows_near_a_hazard():
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    loop = np.column_stack([30 * np.cos(t), 30 * np.sin(t), np.full(len(t), 30.0)])
    near, far = np.array([[30.0, 0, 30]]), np.array([[300.0, 0, 30]])
    assert exposure(loop, near) > 100 * exposure(loop, far)
    assert closeness(loop, near) > closeness(loop, far)


def test_verification_is_exact_about_occlusion():
    city = city_of([box_building(0, 0, 0, 10, 10, 8.0), box_building(1, 0, 14, 10, 6, 30.0)])
    surface = sample_surface(city, shapely.box(-15, -15, 15, 25), 1.0)
    sight = SightLines(scene_mesh(city))
    cam = CameraParams()
    # north of the tall block, looking south over it: the low roof is hidden behind it
    seen = verified_coverage(
        np.array([[0.0, 40.0, 40.0]]), np.array([[0.0, -0.6, -0.8]]), surface, sight, cam
    )[0]
    low_roof = (surface.kind == 1) & (surface.building == 0)
    assert not seen[low_roof].all()
    above = verified_coverage(
        np.array([[0.0, 0.0, 30.0]]), np.array([[0.0, 0.0, -1.0]]), surface, sight, cam
    )[0]
    assert above[low_roof].all()


@pytest.fixture(scope="module")
def plan20():
    sc = load_scenario(DATA / "scenarios" / "thesis_20m.toml")
    return sc, plan_coverage(sc.city, sc.area, sc.interval_m, 2)


def test_the_20m_city_is_covered_by_two_uavs_within_their_limits(plan20):
    _sc, plan = plan20
    assert plan.coverage_fraction >= 0.99 and plan.unreachable_points == 0
    assert plan.feasible and len(plan.uavs) == 2
    lo_a, hi_a = plan.uavs[0].loop.samples_m[:, 2].min(), plan.uavs[0].loop.samples_m[:, 2].max()
    lo_b = plan.uavs[1].loop.samples_m[:, 2].min()
    assert lo_b >= hi_a + UavParams().separation_m - 1e-6 or lo_a >= plan.uavs[1].loop.samples_m[:, 2].max()
    d = json.loads(json.dumps(plan.as_dict()))
    assert {
        "surface_points_m",
        "uavs",
        "coverage_fraction",
        "unreachable_points",
        "exposure",
        "timing_s",
    } <= set(d)
    for u in d["uavs"]:
        path = np.array(u["path_m"])
        assert np.linalg.norm(np.diff(np.vstack([path, path[:1]]), axis=0), axis=1).max() <= 1.0 + 1e-6
        assert all({"position_m", "view_dir", "covers"} <= set(v) for v in u["vantage_points"])
    assert sum(len(v["covers"]) > 0 for u in d["uavs"] for v in u["vantage_points"]) >= 4
    assert d["exposure"]["exposure"] > 0  # the scenario has two hazards


def test_scenario_errors_name_the_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        '[[city.building]]\nshape = "pyramid"\ncenter_m = [0, 0]\nsize_m = [4]\nheight_m = 5\n'
        "[area]\nbounds_m = [0, 0, 1, 1]\n"
    )
    with pytest.raises(InputError, match="pyramid"):
        load_scenario(bad)
    bad.write_text("[area]\nbounds_m = [1, 0, 0, 1]\n")
    with pytest.raises(InputError, match="bounds_m"):
        load_scenario(bad)


def test_hazards_push_the_loop_away():
    from dataclasses import replace

    sc = load_scenario(DATA / "scenarios" / "thesis_20m.toml")
    h = np.array([x.position_m for x in sc.city.hazards])
    plain = plan_coverage(replace(sc.city, hazards=()), sc.area, sc.interval_m, 1)
    wary = plan_coverage(sc.city, sc.area, sc.interval_m, 1)
    s_plain = np.concatenate([u.loop.samples_m for u in plain.uavs])
    s_wary = np.concatenate([u.loop.samples_m for u in wary.uavs])
    assert wary.coverage_fraction >= 0.99
    assert closeness(s_wary, h) < closeness(s_plain, h) and exposure(s_wary, h) < exposure(s_plain, h)


def test_the_closest_approach_of_two_loops_is_the_pairwise_minimum_without_the_pairs():
    from planning.coverage.path import closest_approach_m

    rng = np.random.default_rng(5)
    a, b = rng.uniform(-50, 50, (300, 3)), rng.uniform(-50, 50, (200, 3)) + np.array([30.0, 0.0, 10.0])
    brute = float(np.min(np.linalg.norm(a[:, None, :] - b[None], axis=-1)))
    assert closest_approach_m(a, b) == pytest.approx(brute) and closest_approach_m(b, a) == pytest.approx(
        brute
    )
    # the whole CBD's two longest loops: 40,483 x 193,172 samples, 175 GiB as pairs
    long_a = np.column_stack([np.linspace(0, 40_000, 40_483), np.zeros(40_483), np.full(40_483, 300.0)])
    long_b = np.column_stack(
        [np.linspace(0, 190_000, 193_172), np.full(193_172, 25.0), np.full(193_172, 310.0)]
    )
    assert closest_approach_m(long_a, long_b) == pytest.approx(np.hypot(25.0, 10.0), abs=0.6)
