"""The perch planner checked independently: Open3D ray casting on the extruded city.

For random cities, every reported feasible portion (POI) or point (FOI) must see the
target unobstructed and in range, and every sampled rejected spot must be blocked, out
of range or (FOI) not facing it.
"""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import assume, event, given
from hypothesis import strategies as st

from planning.city.mesh import city_mesh
from planning.errors import InputError, NoSolutionError
from planning.perch import Foi, PerchParams, Poi, plan_perch
from planning.visibility import SightLines
from tests.planning.synthetic import box_building, city_of

BOUNDARY_M = 2e-3  # samples this close to a portion's end are not decisive either way


@st.composite
def random_city(draw):
    n = draw(st.integers(2, 7))
    buildings = []
    for i in range(n):
        x, y = draw(st.floats(-40, 40)), draw(st.floats(-40, 40))
        w, d = draw(st.floats(4, 25)), draw(st.floats(4, 25))
        top = draw(st.floats(3, 30))
        raised = draw(st.booleans()) and draw(st.booleans())
        base = draw(st.floats(2, top - 1)) if raised and top > 4 else 0.0
        b = box_building(i, x, y, w, d, top, base, draw(st.floats(0, 90)))
        if any(b.footprint.intersects(o.footprint) for o in buildings):
            continue
        buildings.append(b)
    assume(len(buildings) >= 2)
    return city_of(buildings)


def _outside_solids(city, p) -> bool:
    pt = shapely.Point(p[0], p[1])
    return not any(
        b.footprint.buffer(0.05).contains(pt) and b.base_m - 0.05 <= p[2] <= b.top_m + 0.05
        for b in city.buildings
    )


def _inside_bounds(city, u: float, v: float) -> tuple[float, float]:
    xmin, ymin, xmax, ymax = city.bounds_m
    return xmin + u * (xmax - xmin), ymin + v * (ymax - ymin)


@given(random_city(), st.floats(0, 1), st.floats(0, 1), st.floats(0, 25), st.floats(20, 60))
def test_poi_feasible_portions_are_clear_and_rejected_are_not(city, u, v, z, range_m):
    poi = np.array([*_inside_bounds(city, u, v), z])
    assume(_outside_solids(city, poi))
    params = PerchParams(camera_range_m=range_m)
    try:
        plan = plan_perch(city, Poi(tuple(poi)), params)
    except NoSolutionError:
        return
    sight = SightLines(city_mesh(city))
    rng = np.random.default_rng(0)
    seg = plan.feasible_edges_m
    length = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1)
    t = rng.uniform(0, 1, (len(seg), 20))
    pts = seg[:, None, 0] + t[..., None] * (seg[:, None, 1] - seg[:, None, 0])
    inner = (np.minimum(t, 1 - t) * length[:, None] > BOUNDARY_M).ravel()
    pts = pts.reshape(-1, 3)[inner]
    assert np.all(np.linalg.norm(pts - poi, axis=1) <= range_m + 1e-6)
    event("poi planned")
    assert np.all(sight.clear(pts, poi)), "a reported feasible spot cannot see the POI"
    for p in plan.perches:
        assert sight.clear(np.array([p.position_m]), poi)[0]

    # rejected: points on candidate edges that no feasible portion covers
    ce = plan.candidate_edges
    t = rng.uniform(0, 1, (len(ce), 40))
    cand = (ce.a[:, None] + t[..., None] * (ce.b - ce.a)[:, None]).reshape(-1, 3)
    if len(seg):
        d = _distance_to_segments(cand, seg)
        cand = cand[d > BOUNDARY_M]
    in_range = np.linalg.norm(cand - poi, axis=1) <= range_m - BOUNDARY_M
    cand = cand[in_range]
    if len(cand):
        clear = sight.clear(cand, poi)
        assert not clear.any(), f"{clear.sum()} rejected spots can see the POI after all"


def _distance_to_segments(p: np.ndarray, seg: np.ndarray) -> np.ndarray:
    a, b = seg[:, 0], seg[:, 1]
    d = b - a
    w = p[:, None, :] - a[None]
    t = np.clip(np.einsum("nsk,sk->ns", w, d) / np.maximum(np.einsum("sk,sk->s", d, d), 1e-12), 0, 1)
    closest = a[None] + t[..., None] * d[None]
    return np.linalg.norm(p[:, None, :] - closest, axis=2).min(axis=1)


@given(random_city(), st.floats(0, 1), st.floats(0, 1), st.floats(2, 6), st.booleans())
def test_foi_feasible_points_see_the_whole_face(city, u, v, size, vertical):
    x, y = _inside_bounds(city, u * 0.8, v * 0.8)
    if vertical:
        k = np.array([[x, y, 0.0], [x + size, y, 0.0], [x + size, y, size], [x, y, size]])
    else:
        k = np.array([[x, y, 0.0], [x + size, y, 0.0], [x + size, y + size, 0.0], [x, y + size, 0.0]])
    foi_poly = shapely.box(*k[:, :2].min(axis=0), *k[:, :2].max(axis=0)).buffer(0.5)
    assume(not any(b.footprint.intersects(foi_poly) for b in city.buildings))
    params = PerchParams(edge_step_m=0.5)
    try:
        plan = plan_perch(city, Foi(tuple(map(tuple, k))), params)
    except (NoSolutionError, InputError):
        return
    sight = SightLines(city_mesh(city))
    event("foi planned")
    u = np.linspace(0.02, 0.98, 6)
    grid = np.array([k[0] + a * (k[1] - k[0]) + b * (k[3] - k[0]) for a in u for b in u])
    fp = plan.feasible_points_m
    for q in grid:
        assert np.all(sight.clear(fp, q)), "a feasible point cannot see part of the FOI"
    assert np.all(np.linalg.norm(fp[:, None] - k[None], axis=2) <= params.camera_range_m + 1e-6)
