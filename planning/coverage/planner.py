"""The coverage planner end to end (thesis ch. 2), with a timing for every stage.

1. sampling: surface points with normals (``surface``);
2. visibility: each point's sky, one batched ray cast (``horizon``); points no admissible
   camera can image are set aside as unreachable;
3. stage I, view directions by PSO (``view_search``), run greedily: PSO only for a
   still-uncovered point, hardest first, scoring what it newly covers - the thesis's
   optimizer, a fraction of its one run per point (``vantage_set``);
4. stage II, the vantage set (``selection``): set cover (ILP, greedy beyond) or the GA;
   with hazards a view's cost grows with its closeness to them;

   with an engine (``ray_tiles``) stages 2-4 run per tile on a cluster and the tiles'
   sets are merged into one cover (``tiles``);
5. sequencing: tours per UAV (``sequence``);
6. paths: a closed C2 B-spline per UAV within the airframe's limits (``path``); each
   photo is taken from the loop sample nearest its vantage point, gimbal re-aimed;
7. verification: exact ray casts from those photo positions (``verify``) - the coverage
   a plan reports.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Protocol

import numpy as np
import shapely

from planning.city.model import City
from planning.coverage.camera import aim, reachable
from planning.coverage.hazard import KEEP_OUT_MARGIN_M, KeepOut, closeness, exposure, path_hazard
from planning.coverage.horizon import Horizon, scene_mesh
from planning.coverage.params import CoverageParams
from planning.coverage.path import Loop, check_loop, fly_loops
from planning.coverage.sequence import plan_tours
from planning.coverage.stage import Progress, Stage, StageRun
from planning.coverage.surface import SurfacePoints, sample_surface
from planning.coverage.vantage_set import find_vantage_set
from planning.coverage.verify import verified_coverage
from planning.coverage.view_search import View
from planning.errors import InputError, NoSolutionError
from planning.visibility import SightLines

if TYPE_CHECKING:
    from planning.coverage.tiles import TiledVantage


@dataclass(frozen=True)
class VantagePoint:
    position_m: np.ndarray  # where the photo is taken (on the loop)
    view_dir: np.ndarray  # unit gimbal axis, ENU
    target: int  # the surface point the view was built for
    covers: np.ndarray  # surface point ids imaged (verified)


@dataclass(frozen=True)
class UavPlan:
    vantage_points: list[VantagePoint]
    loop: Loop

    @property
    def length_m(self) -> float:
        return self.loop.length_m


@dataclass(frozen=True)
class CoveragePlan:
    surface: SurfacePoints
    uavs: list[UavPlan]
    reachable: np.ndarray  # (N,) bool
    covered: np.ndarray  # (N,) bool, verified
    exposure: dict[str, float]
    timing_s: dict[str, float]
    notes: dict[str, str] = field(default_factory=dict)
    candidates: int = 0
    tiles: tuple = ()  # a tiled plan's per-tile report (``TileReport``); empty in one process

    @property
    def coverage_fraction(self) -> float:
        """Verified share of the reachable surface points."""
        return float(self.covered[self.reachable].mean()) if self.reachable.any() else 1.0

    @property
    def unreachable_points(self) -> int:
        return int((~self.reachable).sum())

    @property
    def feasible(self) -> bool:
        return all(u.loop.check.ok for u in self.uavs)

    def as_dict(self) -> dict:
        return {
            "surface_points_m": np.round(self.surface.xyz_m, 3).tolist(),
            "uavs": [
                {
                    "vantage_points": [
                        {
                            "position_m": np.round(v.position_m, 3).tolist(),
                            "view_dir": np.round(v.view_dir, 4).tolist(),
                            "covers": v.covers.tolist(),
                        }
                        for v in u.vantage_points
                    ],
                    "path_m": np.round(u.loop.samples_m, 3).tolist(),
                    "length_m": round(u.length_m, 2),
                    "limits": {
                        "ok": u.loop.check.ok,
                        "violations": list(u.loop.check.violations),
                        "turn_radius_min_m": round(1 / max(u.loop.check.curvature_max, 1e-9), 2),
                        "climb_max_deg": round(u.loop.check.climb_max_deg, 2),
                        "clearance_min_m": round(u.loop.check.clearance_min_m, 2),
                    },
                }
                for u in self.uavs
            ],
            "coverage_fraction": round(self.coverage_fraction, 5),
            "covered_points": int(self.covered.sum()),
            "reachable_points": int(self.reachable.sum()),
            "unreachable_points": self.unreachable_points,
            "exposure": {k: round(v, 6) for k, v in self.exposure.items()},
            "feasible": self.feasible,
            "notes": self.notes,
            "timing_s": {k: round(v, 4) for k, v in self.timing_s.items()},
            **({"tiles": [t.as_dict() for t in self.tiles]} if self.tiles else {}),
        }


def cruise_altitude(city: City, area, params: CoverageParams) -> float:
    """The height greedy views fly at: clear of the tallest building near the area by the
    clearance and at least R_min above the ground, unless the parameters fix it."""
    if params.cruise_altitude_m is not None:
        return params.cruise_altitude_m
    near = city.tree.query(area.buffer(params.camera.range_min_m), predicate="intersects")
    top = float(city.top_m[near].max()) if len(near) else 0.0
    ground = 0.0
    if city.terrain is not None:
        x0, y0, x1, y1 = area.bounds
        g = np.stack(np.meshgrid(np.linspace(x0, x1, 20), np.linspace(y0, y1, 20)), axis=-1).reshape(-1, 2)
        ground = float(city.terrain.height_at(g[:, 0], g[:, 1]).max())
    return max(
        top + 2 * params.uav.clearance_m, ground + params.camera.range_min_m, params.uav.altitude_min_m
    )


class VantageEngine(Protocol):
    """Where stages I and II run when not in this process (``planning.coverage.ray_tiles``)."""

    def vantage_set(
        self,
        city: City,
        area,
        surface: SurfacePoints,
        cruise_m: float,
        params: CoverageParams,
        keep_out: KeepOut | None,
        run: StageRun,
    ) -> TiledVantage: ...


def plan_coverage(
    city: City,
    area: shapely.Polygon,
    interval_m: float,
    uavs: int = 1,
    params: CoverageParams | None = None,
    progress: Progress | None = None,
    engine: VantageEngine | None = None,
) -> CoveragePlan:
    """The plan, in this process, or with ``engine`` its stages I and II per tile there."""
    if uavs < 1:
        raise InputError("--uavs must be at least 1")
    params = params or CoverageParams()  # validated where it is made
    run = StageRun(progress)
    hazards = hazard_positions(city)
    notes: dict[str, str] = {}

    with run.stage(Stage.SAMPLING):
        surface = sample_surface(city, area, interval_m)
    if not len(surface):
        raise InputError("the area holds no surface to cover (check [area] bounds_m and the map)")
    keep_out = None
    if params.hazard_keep_out_m > 0 and len(hazards):
        # the loops keep a margin beyond the fence's circle: the legs between waypoints are chords
        keep_out = KeepOut(hazards, params.hazard_keep_out_m + KEEP_OUT_MARGIN_M)
    cruise = cruise_altitude(city, area, params)
    tiles: tuple = ()
    if engine is None:
        with run.stage(Stage.VISIBILITY):
            sight = SightLines(scene_mesh(city))
            horizon = Horizon(surface.xyz_m, surface.normal, sight, params.horizon_step_deg)
            reach = reachable(surface, horizon, params.camera)
        rng = np.random.default_rng(params.seed)
        found = find_vantage_set(surface, horizon, reach, params, rng, hazards, cruise, keep_out, run)
    else:
        tiled = engine.vantage_set(city, area, surface, cruise, params, keep_out, run)
        found, reach, tiles = tiled.found, tiled.reach, tiled.tiles
        notes["tiles"] = tiled.describe()
        sight = SightLines(scene_mesh(city))
    if not found.views:
        where = f" from outside the {params.hazard_keep_out_m:g} m hazard keep-out" if keep_out else ""
        raise NoSolutionError(f"no camera configuration{where} images any surface point")
    notes["selection"] = found.how
    notes["cruise_altitude_m"] = f"{cruise:.1f}"
    plan = fly_vantage_set(city, surface, reach, found.views, uavs, params, sight, run, notes, keep_out)
    return replace(plan, candidates=found.candidates, tiles=tiles)


def hazard_positions(city: City) -> np.ndarray:
    return np.array([h.position_m for h in city.hazards], float).reshape(-1, 3)


def fly_vantage_set(
    city: City,
    surface: SurfacePoints,
    reach: np.ndarray,
    vantage: list[View],
    uavs: int,
    params: CoverageParams,
    sight: SightLines,
    run: StageRun,
    notes: dict[str, str],
    keep_out: KeepOut | None,
) -> CoveragePlan:
    """Sequencing, paths and the exact verification of a vantage set: the same for a plan
    made in one process and one made in tiles.

    Long because the loops are chosen by what their photos verifiably image, which ties
    the paths and the verification together; each step is commented."""
    hazards = hazard_positions(city)
    cam = params.camera
    chosen_pos = np.array([v.position_m for v in vantage])
    with run.stage(Stage.SEQUENCING):
        k = min(uavs, len(vantage))
        if k < uavs:
            notes["uavs"] = f"{len(vantage)} vantage points for {uavs} UAVs: {k} fly"
        tours, how = plan_tours(chosen_pos, k, params.uav.climb_max_deg)
        if not tours or any(not t for t in tours):
            raise NoSolutionError("no visiting order respects the climb/dive limit")
    notes["sequencing"] = how
    with run.stage(Stage.PATHS):
        import open3d as o3d

        scene = o3d.t.geometry.RaycastingScene()
        mesh = scene_mesh(city)
        scene.add_triangles(
            o3d.core.Tensor(mesh.vertices.astype(np.float32)),
            o3d.core.Tensor(mesh.triangles.astype(np.uint32)),
        )

        def clearance(samples):
            d = scene.compute_distance(o3d.core.Tensor(samples.astype(np.float32))).numpy()
            ground = (
                city.terrain.height_at(samples[:, 0], samples[:, 1])
                if city.terrain
                else np.zeros(len(samples))
            )
            return np.minimum(d, samples[:, 2] - ground)

        loops, photos = [], []  # per UAV: its loop, and (photos, what they image) on it
        for t in tours:
            # of the flyable loops, scored by what their photos (with repair photos along
            # them) image: within half a percent of the best, the safest, else the shortest
            options = fly_loops(chosen_pos[t], params.uav, clearance, keep_out=keep_out)
            results = []
            for loop in options:
                vps, got = _photos(loop, t, vantage, surface, sight, cam)
                _repair_on_loops([UavPlan(vps, loop)], surface, sight, cam, reach, got)
                results.append((vps, got))
            seen = [int((got & reach).sum()) for _, got in results]
            good = [k for k, n in enumerate(seen) if n >= 0.995 * max(seen)]
            if len(hazards):
                rank = [path_hazard(options[k].samples_m, hazards, params.hazard_fitness) for k in good]
            else:
                rank = [options[k].length_m for k in good]
            pick = good[int(np.argmin(rank))]
            loops.append(options[pick])
            photos.append(results[pick])
        # separation: each further UAV flies its whole loop a band above the one before
        for i in range(1, len(loops)):
            floor = float(loops[i - 1].samples_m[:, 2].max()) + params.uav.separation_m
            dz = max(floor - float(loops[i].samples_m[:, 2].min()), 0.0)
            if dz > 0:  # a raised loop takes its photos afresh
                loops[i] = _raised(loops[i], dz, params.uav, clearance, keep_out)
                photos[i] = None
    if len(loops) > 1:
        gap = min(
            float(np.min(np.linalg.norm(a.samples_m[:, None, :] - b.samples_m[None], axis=-1)))
            for i, a in enumerate(loops)
            for b in loops[i + 1 :]
        )
        notes["separation"] = (
            f"altitude bands {params.uav.separation_m:g} m apart; closest approach {gap:.1f} m"
        )
    with run.stage(Stage.VERIFICATION):
        plans, covered = [], np.zeros(len(surface), bool)
        for t, loop, taken in zip(tours, loops, photos, strict=True):
            vps, seen = taken if taken is not None else _photos(loop, t, vantage, surface, sight, cam)
            covered |= seen
            plans.append(UavPlan(vps, loop))
        _repair_on_loops(plans, surface, sight, cam, reach, covered)  # what no single loop saw
        added = sum(len(u.vantage_points) - len(t) for u, t in zip(plans, tours, strict=True))
        if added:
            notes["repair"] = f"{added} photos added along the loops for points the vantage set missed"
    all_samples = np.concatenate([u.loop.samples_m for u in plans])
    hz = {
        "exposure": sum(exposure(u.loop.samples_m, hazards) for u in plans) if len(hazards) else 0.0,
        "min_distance": closeness(all_samples, hazards) if len(hazards) else 0.0,
    }
    for i, u in enumerate(plans):
        if not u.loop.check.ok:
            notes[f"uav{i + 1}"] = "limits not met: " + "; ".join(u.loop.check.violations)
    return CoveragePlan(surface, plans, reach, covered, hz, run.timer.as_dict(), notes)


def _repair_on_loops(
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
    added, skipped = 0, np.zeros(len(surface), bool)
    for _ in range(rounds):
        todo = np.flatnonzero(reach & ~covered & ~skipped)
        if not len(todo):
            break
        t = int(todo[0])
        v = surface.xyz_m[t] - pts
        r = np.linalg.norm(v, axis=1)
        ok = (r >= cam.range_min_m) & (r <= cam.range_max_m)
        ok &= -np.einsum("ij,j->i", v, surface.normal[t]) >= np.cos(np.radians(cam.incidence_max_deg)) * r
        cand = np.flatnonzero(ok)
        if len(cand):
            lifted = surface.xyz_m[t] + surface.normal[t] * 0.05
            cand = cand[sight.clear(np.broadcast_to(lifted, (len(cand), 3)), pts[cand])]
        if not len(cand):
            skipped[t] = True
            continue
        cand = cand[np.linspace(0, len(cand) - 1, min(per_point, len(cand))).astype(int)]
        axes = aim(pts[cand], np.broadcast_to(surface.xyz_m[t], (len(cand), 3)), cam)
        seen = verified_coverage(pts[cand], axes, surface, sight, cam)
        gain = (seen & ~covered).sum(axis=1)
        best = int(np.argmax(gain))
        if gain[best] == 0:
            skipped[t] = True
            continue
        c = cand[best]
        covered |= seen[best]
        plans[owner[c]].vantage_points.append(VantagePoint(pts[c], axes[best], t, np.flatnonzero(seen[best])))
        added += 1
    return added


def _photos(loop, tour, vantage, surface, sight, cam):
    """A photo per vantage point of the tour, from the loop sample nearest it, the gimbal
    aimed at its target: (vantage points, what they image together, verified)."""
    vps, seen_all = [], np.zeros(len(surface), bool)
    for j in tour:
        view = vantage[j]
        near = loop.samples_m[np.argmin(np.linalg.norm(loop.samples_m - view.position_m, axis=1))]
        axis = aim(near, surface.xyz_m[view.target], cam)
        seen = verified_coverage(near[None], axis[None], surface, sight, cam)[0]
        seen_all |= seen
        vps.append(VantagePoint(near, axis, view.target, np.flatnonzero(seen)))
    return vps, seen_all


def _raised(loop: Loop, dz_m: float, uav, clearance, keep_out: KeepOut | None) -> Loop:
    if dz_m == 0:
        return loop
    samples = loop.samples_m + np.array([0.0, 0.0, dz_m])
    return replace(loop, samples_m=samples, check=check_loop(samples, uav, clearance, keep_out))
