"""Stages 2-4 of a coverage plan per tile on Ray: a local runtime of N workers, or an
existing cluster joined by address.

What crosses the object store, and how often:
- the city mesh, put once; every worker is an actor that builds its Open3D ray-casting
  scene from it once, in its constructor, not per task;
- each tile's own surface points (for its skies) and its window (for its views), put once;
- each tile's skies stay in the store where its worker left them; a neighbour's task gets
  them by reference (zero-copy on the same node), never through the planner's process.

Ray is an optional dependency (``vantage[cluster]``), imported only here and only when a
plan asks for workers. A task that raises, or a worker that dies, ends the plan with the
tile's name: a plan is never silently short of a tile.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from planning.city.mesh import TriangleMesh
from planning.city.model import City
from planning.coverage.hazard import KeepOut
from planning.coverage.horizon import scene_mesh
from planning.coverage.params import CoverageParams
from planning.coverage.stage import Stage, StageRun
from planning.coverage.surface import SurfacePoints
from planning.coverage.tiles import (
    TiledVantage,
    TileJob,
    TileReport,
    TileVantage,
    merge_vantage,
    overlap_m,
    split_area,
    surface_bytes,
    tile_jobs,
    tile_sky,
    tile_vantage,
)
from planning.errors import InputError, TaskFailedError
from planning.visibility import SightLines

TILE_M = 100.0  # default tile side: several tiles per worker on a district, so none waits long


class TileWorker:
    """One per Ray worker: the city's ray-casting scene, built once, and the tile work."""

    def __init__(self, mesh: TriangleMesh, vantage: Callable[..., TileVantage] = tile_vantage) -> None:
        self.sight = SightLines(mesh)
        self.vantage_fn = vantage

    def sky(self, surface: SurfacePoints, step_deg: float) -> tuple[np.ndarray, float]:
        start = time.perf_counter()
        t_hit = tile_sky(self.sight, surface, step_deg)
        return t_hit, time.perf_counter() - start

    def vantage(self, job: TileJob, window: SurfacePoints, *skies: np.ndarray) -> TileVantage:
        return self.vantage_fn(job, window, *skies)


class RayTiles:
    """A ``VantageEngine`` on Ray. Use as a context manager: a runtime it started is
    stopped on the way out, however the plan ends (an existing cluster is left running)."""

    def __init__(
        self,
        workers: int | None = None,
        address: str | None = None,
        tile_m: float = TILE_M,
        vantage: Callable[..., TileVantage] = tile_vantage,
    ) -> None:
        if workers is not None and workers < 1:
            raise InputError(f"--workers {workers}: at least 1")
        if tile_m <= 0:
            raise InputError(f"--tile-m {tile_m:g}: the tile size must be positive")
        self.workers, self.address, self.tile_m, self.vantage_fn = workers, address, tile_m, vantage
        self._started = False
        self._ray: Any = None

    def __enter__(self) -> RayTiles:
        try:
            import ray
        except ImportError as exc:
            raise InputError("Ray is not installed: pip install 'vantage[cluster]'") from exc
        self._ray = ray
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {
                "include_dashboard": False,
                "configure_logging": False,
                "log_to_driver": False,
            }
            try:
                if self.address:
                    ray.init(address=self.address, **kwargs)
                else:
                    ray.init(num_cpus=self.workers or 1, **kwargs)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                where = f"the Ray cluster at {self.address}" if self.address else "a local Ray runtime"
                raise InputError(f"could not start or join {where}: {exc}") from exc
            self._started = True
        return self

    def __exit__(self, *exc_info) -> None:
        if self._started:
            self._ray.shutdown()
            self._started = False

    def _actor_count(self) -> int:
        if self.workers:
            return self.workers
        return max(int(self._ray.cluster_resources().get("CPU", 1)), 1)

    def vantage_set(
        self,
        city: City,
        area,
        surface: SurfacePoints,
        cruise_m: float,
        params: CoverageParams,
        keep_out: KeepOut | None,
        run: StageRun,
    ) -> TiledVantage:
        """Long because it is the plan's two distributed phases and their bookkeeping:
        skies per tile, then views and selection per tile, then the merge."""
        ray = self._ray
        if ray is None:
            raise RuntimeError("RayTiles is used inside a with block")
        hazards = np.array([h.position_m for h in city.hazards], float).reshape(-1, 3)
        ground = float(surface.xyz_m[:, 2].min())
        grid = split_area(area, surface, self.tile_m, overlap_m(cruise_m, ground, params.camera))
        jobs = tile_jobs(grid, surface, cruise_m, params, hazards, keep_out)
        mesh = scene_mesh(city)
        shared = int(mesh.vertices.nbytes + mesh.triangles.nbytes + mesh.building.nbytes)
        mesh_ref = ray.put(mesh)
        worker_cls = ray.remote(num_cpus=1)(TileWorker)
        actors = [
            worker_cls.remote(mesh_ref, self.vantage_fn) for _ in range(min(self._actor_count(), len(jobs)))
        ]
        try:
            with run.timed(Stage.VISIBILITY):
                own = [ray.put(surface.subset(grid.own(t))) for t in grid.tiles]
                skies = self._each(
                    actors,
                    jobs,
                    lambda a, j: a.sky.options(num_returns=2).remote(
                        own[j.tile.index], params.horizon_step_deg
                    ),
                    Stage.VISIBILITY,
                    run,
                    fetch=False,
                )
                sky_refs = [s[0] for s in skies]
                sky_s = ray.get([s[1] for s in skies])
            with run.timed(Stage.VIEWS):
                windows = [ray.put(surface.subset(j.window)) for j in jobs]
                results = self._each(
                    actors,
                    jobs,
                    lambda a, j: a.vantage.remote(
                        j, windows[j.tile.index], *[sky_refs[u] for u, _ in j.sources]
                    ),
                    Stage.VIEWS,
                    run,
                    fetch=True,
                )
        finally:
            for a in actors:
                ray.kill(a)
        with run.stage(Stage.MERGE):
            found, dropped = merge_vantage(results, len(surface))
            reach = np.zeros(len(surface), bool)
            for t, r in zip(grid.tiles, results, strict=True):
                reach[grid.own(t)] = r.reach
        per_point = 4 * int(np.prod(ray.get(sky_refs[0]).shape[1:])) if sky_refs else 0
        reports = tuple(
            _report(j, r, s, surface, per_point) for j, r, s in zip(jobs, results, sky_s, strict=True)
        )
        return TiledVantage(found, reach, reports, dropped, len(actors), shared)

    def _each(
        self, actors, jobs: Sequence[TileJob], submit, stage: Stage, run: StageRun, fetch: bool
    ) -> list:
        """Every job on the next idle actor, in tile order; per-tile progress as each ends.
        With ``fetch`` the answers come back; without, their references (the data stays)."""
        ray = self._ray
        out: list = [None] * len(jobs)
        idle, pending, queue = list(actors), {}, list(jobs)
        done = 0
        run.say(stage, 0, len(jobs))
        while queue or pending:
            while idle and queue:
                job, actor = queue.pop(0), idle.pop(0)
                refs = submit(actor, job)
                first = refs[0] if isinstance(refs, list) else refs
                pending[first] = (job, actor, refs)
            ready, _ = ray.wait(list(pending), num_returns=1)
            job, actor, refs = pending.pop(ready[0])
            try:
                value = ray.get(refs) if fetch else refs
                if not fetch:
                    ray.get(refs[1])  # the task's own failure shows here, not in a neighbour
            except ray.exceptions.RayError as exc:
                raise TaskFailedError(f"{job.tile.name} failed in {stage.label}: {_cause(exc)}") from exc
            out[job.tile.index] = value
            idle.append(actor)
            done += 1
            run.say(stage, done, len(jobs))
        return out


def _cause(exc: Exception) -> str:
    cause = getattr(exc, "cause", None)
    if isinstance(cause, BaseException):
        return f"{type(cause).__name__}: {cause}"
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__


def _report(
    job: TileJob, r: TileVantage, sky_s: float, surface: SurfacePoints, sky_point_bytes: int
) -> TileReport:
    """Object-store traffic counted from the arrays' sizes: in, the tile's own points (for
    its skies), its window and the skies it borrows; out, its skies and its answer."""
    borrowed = len(job.window) - job.own
    answer = sum(c.nbytes for c in r.covers) + 48 * len(r.found.views) + r.reach.nbytes
    return TileReport(
        job.tile.name,
        job.own,
        len(job.window),
        r.found.candidates,
        len(r.found.views),
        {Stage.VISIBILITY.value: sky_s, **{k: v for k, v in r.timing_s.items() if k != "total"}},
        bytes_in=surface_bytes(surface.subset(job.window[: job.own]))
        + surface_bytes(surface.subset(job.window))
        + sky_point_bytes * borrowed,
        bytes_out=sky_point_bytes * job.own + answer,
    )
