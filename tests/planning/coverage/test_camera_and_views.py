"""Camera model (sec. 2.3.2), visibility maps, and the view search of stage I (sec. 2.5)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planning.coverage.camera import aim, imaged, place, reachable
from planning.coverage.horizon import Horizon, scene_mesh
from planning.coverage.params import CameraParams, PsoParams
from planning.coverage.scenario import load_scenario
from planning.coverage.surface import FACADE, ROOF, sample_surface
from planning.coverage.view_search import ViewFitness, brute_force_view, pso_view
from planning.visibility import SightLines
from tests.conftest import DATA
from tests.planning.synthetic import box_building, city_of

CAM = CameraParams()


@given(st.floats(0, np.radians(50)), st.floats(0, 2 * np.pi), st.floats(10, 300))
def test_axis_keeps_the_target_theta0_inside_the_view(alpha, beta, radius):
    target = np.array([3.0, -2.0, 1.0])
    pos, axis = place(target, np.array(radius), alpha, beta, CAM)
    assert np.linalg.norm(pos - target) == pytest.approx(radius)
    off = np.degrees(np.arccos(np.clip(np.dot(axis, (target - pos) / radius), -1, 1)))
    limit = CAM.aov_deg / 2 - CAM.theta0_deg
    if np.degrees(alpha) <= limit:
        assert np.allclose(axis, [0, 0, -1])  # straight down sees the most
        assert off == pytest.approx(np.degrees(alpha), abs=1e-6)
    else:
        assert off == pytest.approx(limit, abs=1e-6)
    assert np.allclose(aim(pos, target, CAM), axis, atol=1e-9)


@pytest.fixture(scope="module")
def block():
    city = city_of([box_building(0, 0, 0, 10, 10, 8.0)])
    import shapely

    surface = sample_surface(city, shapely.box(-15, -15, 15, 15), 1.0)
    sight = SightLines(scene_mesh(city))
    return city, surface, sight, Horizon(surface.xyz_m, surface.normal, sight, 3.0)


def test_surface_has_roof_facades_and_ground_with_outward_normals(block):
    _city, surface, _, _ = block
    roof = surface.kind == ROOF
    assert roof.sum() == 100 and np.allclose(surface.normal[roof], [0, 0, 1])
    facade = surface.kind == FACADE
    # a facade normal points away from the building's centre
    assert (np.einsum("ij,ij->i", surface.normal[facade][:, :2], surface.xyz_m[facade][:, :2]) > 0).all()
    assert not (np.abs(surface.xyz_m[surface.kind == 0][:, :2]) < 5).all(axis=1).any()  # no ground under it


def test_horizon_never_claims_a_view_the_exact_cast_refuses(block):
    _, surface, sight, hz = block
    rng = np.random.default_rng(3)
    cams = np.column_stack([rng.uniform(-40, 40, 400), rng.uniform(-40, 40, 400), rng.uniform(1, 40, 400)])
    idx = rng.integers(len(surface), size=400)
    approx = hz.clear(idx, cams)
    exact = sight.clear(surface.xyz_m[idx] + surface.normal[idx] * 0.05, cams)
    assert not (approx & ~exact).any()
    assert (approx == exact).mean() > 0.9


def test_imaged_respects_range_view_and_facing(block):
    _, surface, _, hz = block
    pos, axis = np.array([[0.0, 0.0, 30.0]]), np.array([[0.0, 0.0, -1.0]])
    seen = imaged(pos, axis, surface, hz, CAM)[0]
    assert seen[surface.kind == ROOF].all()  # 22 m above the roof, straight down
    assert not seen[surface.kind == FACADE].any()  # walls are edge-on from overhead
    near = imaged(np.array([[0.0, 0.0, 12.0]]), axis, surface, hz, CAM)[0]
    assert not near[surface.kind == ROOF].any()  # 4 m away is inside R_min
    assert reachable(surface, hz, CAM).mean() > 0.95


def test_pso_on_the_thesis_4m_case_reproduces_fig_2_6():
    plain = load_scenario(DATA / "scenarios" / "thesis_4m.toml")
    hazard = load_scenario(DATA / "scenarios" / "thesis_4m_hazard.toml")
    surface = sample_surface(plain.city, plain.area, plain.interval_m)
    assert len(surface) == 4
    hz = Horizon(surface.xyz_m, surface.normal, SightLines(scene_mesh(plain.city)))
    h = np.array(hazard.city.hazards[0].position_m)
    rng = np.random.default_rng(0)
    free, safe = [], []
    for i in range(4):
        r = rng.uniform(10, 60)
        v = pso_view(ViewFitness(surface, hz, CAM), i, r, PsoParams(), np.random.default_rng(i))
        assert v.fitness == 4  # each camera covers all four points (fig. 2.6a)
        w = pso_view(ViewFitness(surface, hz, CAM, [h]), i, r, PsoParams(), np.random.default_rng(i))
        assert imaged(w.position_m[None], w.axis[None], surface, hz, CAM, np.array([i]))[0, 0]
        free.append(np.linalg.norm(v.position_m - h))
        safe.append(np.linalg.norm(w.position_m - h))
        # with the hazard it flies as far off as its radius allows (fig. 2.6b)
        best = brute_force_view(ViewFitness(surface, hz, CAM, [h]), i, r, 32)
        assert w.fitness >= 0.98 * best.fitness
    assert np.mean(safe) > np.mean(free)


@settings(max_examples=5, deadline=None)
@given(st.integers(0, 10_000))
def test_pso_nearly_matches_brute_force_at_n32_with_fewer_evaluations(seed):
    _, surface, _, hz = block_city()
    fit = ViewFitness(surface, hz, CAM)
    target = int(np.random.default_rng(seed).integers(len(surface)))
    p = pso_view(fit, target, 25.0, PsoParams(), np.random.default_rng(seed))
    b = brute_force_view(fit, target, 25.0, 32)
    assert p.fitness >= 0.95 * b.fitness
    assert p.evaluations < b.evaluations


_BLOCK = {}


def block_city():
    if not _BLOCK:
        import shapely

        city = city_of([box_building(0, 0, 0, 10, 10, 8.0), box_building(1, 14, 3, 6, 8, 12.0)])
        surface = sample_surface(city, shapely.box(-15, -15, 25, 15), 1.5)
        sight = SightLines(scene_mesh(city))
        _BLOCK["v"] = (city, surface, sight, Horizon(surface.xyz_m, surface.normal, sight, 3.0))
    return _BLOCK["v"]
