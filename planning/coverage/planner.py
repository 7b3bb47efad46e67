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

from dataclasses import replace
from typing import TYPE_CHECKING, Protocol

import numpy as np
import shapely

from planning.city.model import City
from planning.coverage.camera import reachable
from planning.coverage.fleet_size import size_fleet
from planning.coverage.hazard import KEEP_OUT_MARGIN_M, KeepOut, closeness, exposure, hazard_positions
from planning.coverage.horizon import Horizon, scene_mesh
from planning.coverage.params import CoverageParams
from planning.coverage.path import Loop, check_loop, closest_approach_m
from planning.coverage.photos import Clearance, fly_tour, photos_on_loop, repair_on_loops
from planning.coverage.plan import CoveragePlan, UavPlan
from planning.coverage.sequence import plan_tours
from planning.coverage.sky_memory import check_sky_memory
from planning.coverage.stage import Progress, Stage, StageRun
from planning.coverage.surface import SurfacePoints, sample_surface
from planning.coverage.vantage_set import find_vantage_set
from planning.coverage.view_search import View
from planning.errors import InputError, NoSolutionError
from planning.visibility import SightLines

if TYPE_CHECKING:
    from planning.coverage.tiles import TiledVantage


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


class FlyTours(Protocol):
    """The paths stage elsewhere: ``fly_tour`` for each tour, answers in tour order."""

    def __call__(self, tours, vantage, surface, reach, params, keep_out, hazards, run: StageRun) -> list: ...


class VantageEngine(Protocol):
    """Where stages 2-4 and the paths run when not in this process (``ray_tiles``)."""

    fly_tours: FlyTours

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
    revisit_s: float | None = None,
) -> CoveragePlan:
    """The plan, in this process, or with ``engine`` its stages I and II per tile there.
    With ``revisit_s`` the fleet is sized for it (``fleet_size``) and ``uavs`` is ignored."""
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
        check_sky_memory(len(surface), params.horizon_step_deg)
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
    fly = engine.fly_tours if engine is not None else None

    def fly_for(n: int) -> CoveragePlan:
        return fly_vantage_set(
            city, surface, reach, found.views, n, params, sight, run, dict(notes), keep_out, fly
        )

    if revisit_s is None:
        plan = fly_for(uavs)
    else:
        plan, tried = size_fleet(fly_for, revisit_s, len(found.views))
        plan.notes["fleet"] = (
            f"{len(plan.uavs)} UAV(s) for a revisit of {revisit_s:g} s at {plan.airspeed_m_s:g} m/s; "
            f"tried (UAVs: longest loop) {', '.join(t.describe() for t in tried)}"
        )
    return replace(plan, candidates=found.candidates, tiles=tiles, revisit_goal_s=revisit_s)


def plan_coverage_on(
    workers: int,
    city: City,
    area: shapely.Polygon,
    interval_m: float,
    uavs: int = 1,
    params: CoverageParams | None = None,
    progress: Progress | None = None,
) -> CoveragePlan:
    """``plan_coverage`` in this process (``workers`` 0), or in tiles on a local Ray
    runtime of ``workers``: one call a child process can run whole (``gcs.tui.child_process``)."""
    if not workers:
        return plan_coverage(city, area, interval_m, uavs, params, progress)
    from planning.coverage.ray_tiles import RayTiles

    with RayTiles(workers) as engine:
        return plan_coverage(city, area, interval_m, uavs, params, progress, engine)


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
    fly: FlyTours | None = None,
) -> CoveragePlan:
    """Sequencing, paths and the exact verification of a vantage set: the same for a plan
    made in one process and one made in tiles (whose engine flies the tours in parallel)."""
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
        # the engine's workers fly the tours with their own; here only to raise a loop
        clearance = Clearance(scene_mesh(city), city.terrain) if fly is None else None
        if fly is None:
            flown = [
                fly_tour(t, vantage, surface, reach, params, sight, clearance, keep_out, hazards)
                for t in tours
            ]
        else:
            flown = fly(tours, vantage, surface, reach, params, keep_out, hazards, run)
        loops = [loop for loop, _ in flown]
        photos: list = [taken for _, taken in flown]
        # separation: each further UAV flies its whole loop a band above the one before
        for i in range(1, len(loops)):
            floor = float(loops[i - 1].samples_m[:, 2].max()) + params.uav.separation_m
            dz = max(floor - float(loops[i].samples_m[:, 2].min()), 0.0)
            if dz > 0:  # a raised loop takes its photos afresh
                clearance = clearance or Clearance(scene_mesh(city), city.terrain)
                loops[i] = _raised(loops[i], dz, params.uav, clearance, keep_out)
                photos[i] = None
    if len(loops) > 1:
        gap = min(
            closest_approach_m(a.samples_m, b.samples_m) for i, a in enumerate(loops) for b in loops[i + 1 :]
        )
        notes["separation"] = (
            f"altitude bands {params.uav.separation_m:g} m apart; closest approach {gap:.1f} m"
        )
    with run.stage(Stage.VERIFICATION):
        plans, covered = [], np.zeros(len(surface), bool)
        for t, loop, taken in zip(tours, loops, photos, strict=True):
            vps, seen = taken if taken is not None else photos_on_loop(loop, t, vantage, surface, sight, cam)
            covered |= seen
            plans.append(UavPlan(vps, loop))
        repair_on_loops(plans, surface, sight, cam, reach, covered)  # what no single loop saw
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
    return CoveragePlan(
        surface, plans, reach, covered, hz, run.timer.as_dict(), notes, airspeed_m_s=params.uav.airspeed_m_s
    )


def _raised(loop: Loop, dz_m: float, uav, clearance, keep_out: KeepOut | None) -> Loop:
    if dz_m == 0:
        return loop
    samples = loop.samples_m + np.array([0.0, 0.0, dz_m])
    return replace(loop, samples_m=samples, check=check_loop(samples, uav, clearance, keep_out))
