"""Photos along a flown loop: taken from the loop sample nearest each vantage point with
the gimbal re-aimed, repair photos for what they missed, and the choice among a tour's
flyable loops by what their photos verifiably image (exact ray casts, ``verify``)."""

from __future__ import annotations

import numpy as np

from planning.city.mesh import TriangleMesh
from planning.city.model import Terrain
from planning.columns import row_norm
from planning.coverage.camera import aim
from planning.coverage.hazard import KeepOut, path_hazard
from planning.coverage.loop_choice import choose_loop
from planning.coverage.params import CoverageParams
from planning.coverage.path import Loop, fly_loops
from planning.coverage.plan import UavPlan, VantagePoint
from planning.coverage.surface import SurfacePoints
from planning.coverage.verify import verified_coverage
from planning.coverage.view_search import View
from planning.visibility import SightLines


class Clearance:
    """Distance from loop samples to the nearest building or the terrain below (Open3D's
    distance query on the scene mesh), for the airframe's clearance limit."""

    def __init__(self, mesh: TriangleMesh, terrain: Terrain | None) -> None:
        import open3d as o3d

        self._o3d = o3d
        self.scene = o3d.t.geometry.RaycastingScene()
        self.scene.add_triangles(
            o3d.core.Tensor(mesh.vertices.astype(np.float32)),
            o3d.core.Tensor(mesh.triangles.astype(np.uint32)),
        )
        self.terrain = terrain

    def __call__(self, samples: np.ndarray) -> np.ndarray:
        d = self.scene.compute_distance(self._o3d.core.Tensor(samples.astype(np.float32))).numpy()
        ground = (
            self.terrain.height_at(samples[:, 0], samples[:, 1]) if self.terrain else np.zeros(len(samples))
        )
        return np.minimum(d, samples[:, 2] - ground)


def fly_tour(
    tour: list[int],
    vantage: list[View],
    surface: SurfacePoints,
    reach: np.ndarray,
    params: CoverageParams,
    sight: SightLines,
    clearance: Clearance,
    keep_out: KeepOut | None,
    hazards: np.ndarray,
) -> tuple[Loop, tuple[list, np.ndarray]]:
    """One UAV's loop and its photos: of the flyable loops through its tour, the one whose
    photos (with repair photos along them) image most for its length (``loop_choice``);
    with hazards the safest of the nearly as good."""
    cam = params.camera
    options = fly_loops(
        np.array([vantage[j].position_m for j in tour]), params.uav, clearance, keep_out=keep_out
    )
    results = []
    for loop in options:
        vps, got = photos_on_loop(loop, tour, vantage, surface, sight, cam)
        repair_on_loops([UavPlan(vps, loop)], surface, sight, cam, reach, got)
        results.append((vps, got))
    seen = [int((got & reach).sum()) for _, got in results]
    lengths = [loop.length_m for loop in options]
    rank = None
    if len(hazards):
        rank = [path_hazard(o.samples_m, hazards, params.hazard_fitness) for o in options]
    pick = choose_loop(seen, lengths, params.loop_doubling_gain_pct, rank)
    return options[pick], results[pick]


def repair_on_loops(
    plans, surface, sight, cam, reach, covered, per_point: int = 32, rounds: int = 3000
) -> int:
    """Photos along the flown loops for reachable points still unimaged: for the point, the
    loop samples it can be imaged from (range, incidence, clear line), each aimed at it,
    and the one imaging most still-uncovered points is added. ``covered`` is updated."""
    samples = [(u, p) for u, plan in enumerate(plans) for p in plan.loop.samples_m[::3]]
    if not samples:
        return 0
    owner = np.array([u for u, _ in samples])
    pts = np.array([p for _, p in samples])
    added = 0
    # the lowest reachable point neither imaged nor given up, every round: points are only
    # ever imaged or given up, never the other way, so a pointer into the first list of
    # them finds it without scanning the whole surface again (what every round did)
    todo, i = np.flatnonzero(reach & ~covered), 0
    for _ in range(rounds):
        while i < len(todo) and covered[todo[i]]:
            i += 1
        if i == len(todo):
            break
        t = int(todo[i])
        v = surface.xyz_m[t] - pts
        r = row_norm(v)
        ok = (r >= cam.range_min_m) & (r <= cam.range_max_m)
        ok &= -np.einsum("ij,j->i", v, surface.normal[t]) >= np.cos(np.radians(cam.incidence_max_deg)) * r
        cand = np.flatnonzero(ok)
        if len(cand):
            lifted = surface.xyz_m[t] + surface.normal[t] * 0.05
            cand = cand[sight.clear(np.broadcast_to(lifted, (len(cand), 3)), pts[cand])]
        if not len(cand):
            i += 1  # given up: no loop sample sees it
            continue
        cand = cand[np.linspace(0, len(cand) - 1, min(per_point, len(cand))).astype(int)]
        axes = aim(pts[cand], np.broadcast_to(surface.xyz_m[t], (len(cand), 3)), cam)
        seen = verified_coverage(pts[cand], axes, surface, sight, cam)
        gain = (seen & ~covered).sum(axis=1)
        best = int(np.argmax(gain))
        if gain[best] == 0:
            i += 1  # given up: no photo from the loop adds anything
            continue
        c = cand[best]
        covered |= seen[best]
        plans[owner[c]].vantage_points.append(VantagePoint(pts[c], axes[best], t, np.flatnonzero(seen[best])))
        added += 1
    return added


def photos_on_loop(loop, tour, vantage, surface, sight, cam):
    """A photo per vantage point of the tour, from the loop sample nearest it, the gimbal
    aimed at its target: (vantage points, what they image together, verified)."""
    vps, seen_all = [], np.zeros(len(surface), bool)
    for j in tour:
        view = vantage[j]
        near = loop.samples_m[np.argmin(row_norm(loop.samples_m - view.position_m))]
        axis = aim(near, surface.xyz_m[view.target], cam)
        seen = verified_coverage(near[None], axis[None], surface, sight, cam)[0]
        seen_all |= seen
        vps.append(VantagePoint(near, axis, view.target, np.flatnonzero(seen)))
    return vps, seen_all
