"""Stages 2-4 of a coverage plan per tile on Ray: a local runtime of N workers, or an
existing cluster joined by address.

What crosses the object store, and how often:
- the city mesh, put once; every worker is an actor that builds its Open3D ray-casting
  scene from it once, in its constructor, not per task;
- each tile's own surface points (for its skies) and its window (for its views), put once;
- each tile's skies stay in the store where its worker left them; a neighbour's task gets
  them by reference (zero-copy on the same node), never through the planner's process;
- the skies are cast and freed in bands of tiles (``sky_bands``) within a budget (half
  the store by default), so a city's skies need not all fit at once.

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
from planning.city.model import City, Terrain
from planning.coverage.hazard import KeepOut, hazard_positions
from planning.coverage.horizon import Horizon, scene_mesh
from planning.coverage.params import CoverageParams
from planning.coverage.photos import Clearance, fly_tour
from planning.coverage.sky_bands import sky_bands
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

WORKER_CPUS = 1
TILE_M = 100.0  # default tile side: several tiles per worker on a district, so none waits long


class TileWorker:
    """One per Ray worker: the city's ray-casting and distance scenes, built once, and the
    work of a tile or a tour."""

    def __init__(
        self, mesh: TriangleMesh, terrain: Terrain | None, vantage: Callable[..., TileVantage] = tile_vantage
    ) -> None:
        import open3d as o3d

        # a worker is one core: Open3D's ray casts would otherwise take every core of the
        # machine, and N workers would fight over them instead of dividing the work
        o3d.utility.set_max_threads(WORKER_CPUS)
        self.sight = SightLines(mesh)
        self.clearance = Clearance(mesh, terrain)
        self.vantage_fn = vantage

    def sky(self, surface: SurfacePoints, step_deg: float) -> tuple[np.ndarray, float]:
        start = time.perf_counter()
        t_hit = tile_sky(self.sight, surface, step_deg)
        return t_hit, time.perf_counter() - start

    def vantage(self, job: TileJob, window: SurfacePoints, *skies: np.ndarray) -> TileVantage:
        return self.vantage_fn(job, window, *skies)

    def fly(self, tour, vantage, surface, reach, params, keep_out, hazards):
        return fly_tour(tour, vantage, surface, reach, params, self.sight, self.clearance, keep_out, hazards)


class RayTiles:
    """A ``VantageEngine`` on Ray. Use as a context manager: its workers, and a runtime it
    started, are stopped on the way out however the plan ends (a cluster it joined is
    left running)."""

    def __init__(
        self,
        workers: int | None = None,
        address: str | None = None,
        tile_m: float = TILE_M,
        vantage: Callable[..., TileVantage] = tile_vantage,
        sky_budget_bytes: int | None = None,
    ) -> None:
        if workers is not None and workers < 1:
            raise InputError(f"--workers {workers}: at least 1")
        if tile_m <= 0:
            raise InputError(f"--tile-m {tile_m:g}: the tile size must be positive")
        if sky_budget_bytes is not None and sky_budget_bytes <= 0:
            raise InputError(f"--sky-budget-gb {sky_budget_bytes / 1e9:g}: the budget must be positive")
        self.workers, self.address, self.tile_m, self.vantage_fn = workers, address, tile_m, vantage
        self.sky_budget_bytes = sky_budget_bytes
        self._started = False
        self._ray: Any = None
        self._actors: list = []
        self._city: City | None = None
        self.shared_bytes = 0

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
                    _check_listening(self.address)
                    ray.init(address=self.address, **kwargs)
                else:
                    # "local": a runtime of its own, even beside a cluster `ray start` left running
                    ray.init(address="local", num_cpus=self.workers or 1, **kwargs)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                where = f"the Ray cluster at {self.address}" if self.address else "a local Ray runtime"
                raise InputError(f"could not start or join {where}: {exc}") from exc
            self._started = True
        return self

    def __exit__(self, *exc_info) -> None:
        for a in self._actors:
            self._ray.kill(a)
        self._actors = []
        if self._started:
            self._ray.shutdown()
            self._started = False

    def _workers_for(self, city: City, jobs: int) -> list:
        """The actors, made once per city: each builds its scenes from the mesh in the store."""
        ray = self._ray
        if ray is None:
            raise RuntimeError("RayTiles is used inside a with block")
        if self._city is not city:
            for a in self._actors:
                ray.kill(a)
            mesh = scene_mesh(city)
            self.shared_bytes = int(mesh.vertices.nbytes + mesh.triangles.nbytes + mesh.building.nbytes)
            mesh_ref, terrain_ref = ray.put(mesh), ray.put(city.terrain)
            count = self.workers or max(int(ray.cluster_resources().get("CPU", 1)), 1)
            worker_cls = ray.remote(num_cpus=WORKER_CPUS)(TileWorker)
            self._actors = [worker_cls.remote(mesh_ref, terrain_ref, self.vantage_fn) for _ in range(count)]
            self._city = city
        return self._actors[: max(min(len(self._actors), jobs), 1)]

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
        """Skies per tile, then views and selection per tile, band by band within the
        sky budget (one band when all skies fit), then the merge."""
        ray = self._ray
        hazards = hazard_positions(city)
        ground = float(surface.xyz_m[:, 2].min())
        grid = split_area(area, surface, self.tile_m, overlap_m(cruise_m, ground, params.camera))
        jobs = tile_jobs(grid, surface, cruise_m, params, hazards, keep_out)
        actors = self._workers_for(city, len(jobs))
        names = [j.tile.name for j in jobs]
        step = params.horizon_step_deg
        per_point = Horizon.sky_bytes(step)
        bands = sky_bands(
            [[u for u, _ in j.sources] for j in jobs], [j.own * per_point for j in jobs], self._sky_budget()
        )
        sky_refs: dict[int, Any] = {}
        sky_s = [0.0] * len(jobs)
        results: list = [None] * len(jobs)
        cast = found_views = 0
        for band in bands:
            with run.timed(Stage.VISIBILITY):
                own = {t: ray.put(surface.subset(grid.own(grid.tiles[t]))) for t in band.cast}
                skies = self._each(
                    actors,
                    [names[t] for t in band.cast],
                    lambda a, k, ts=band.cast, own=own: a.sky.options(num_returns=2).remote(own[ts[k]], step),
                    Stage.VISIBILITY,
                    run,
                    fetch=False,
                    sizes=[jobs[t].own for t in band.cast],
                    counted=(cast, len(jobs)),
                )
                for t, (sky, seconds) in zip(band.cast, skies, strict=True):
                    sky_refs[t], sky_s[t] = sky, ray.get(seconds)
                skies.clear()  # the skies are held by sky_refs alone, to be freed by the band
                cast += len(band.cast)
            with run.timed(Stage.VIEWS):
                windows = {t: ray.put(surface.subset(jobs[t].window)) for t in band.views}

                def submit(a, k, ts=band.views, windows=windows):
                    job = jobs[ts[k]]
                    return a.vantage.remote(job, windows[ts[k]], *[sky_refs[u] for u, _ in job.sources])

                answers = self._each(
                    actors,
                    [names[t] for t in band.views],
                    submit,
                    Stage.VIEWS,
                    run,
                    fetch=True,
                    # PSO per own point, scored over the window
                    sizes=[jobs[t].own + len(jobs[t].window) / 4 for t in band.views],
                    counted=(found_views, len(jobs)),
                )
                for t, answer in zip(band.views, answers, strict=True):
                    results[t] = answer
                found_views += len(band.views)
            for u in band.free:  # no later window borrows these: the store may free them
                del sky_refs[u]
            own.clear()
            windows.clear()
        with run.stage(Stage.MERGE):
            found, dropped = merge_vantage(results, len(surface))
            reach = np.zeros(len(surface), bool)
            for t, r in zip(grid.tiles, results, strict=True):
                reach[grid.own(t)] = r.reach
        reports = tuple(
            _report(j, r, s, surface, per_point) for j, r, s in zip(jobs, results, sky_s, strict=True)
        )
        held = max(b.live_bytes for b in bands)
        return TiledVantage(found, reach, reports, dropped, len(actors), self.shared_bytes, len(bands), held)

    def _sky_budget(self) -> int:
        """The bytes of skies a plan may hold at once: as asked, else half the cluster's
        object store (the windows and the answers share it)."""
        if self.sky_budget_bytes is not None:
            return self.sky_budget_bytes
        store = self._ray.cluster_resources().get("object_store_memory", 0)
        return int(store / 2) if store > 0 else 2**62

    def fly_tours(self, tours, vantage, surface, reach, params, keep_out, hazards, run: StageRun) -> list:
        """The paths stage, one tour per task; the surface and the vantage set put once."""
        ray = self._ray
        if self._city is None:
            raise RuntimeError("fly_tours follows vantage_set")
        actors = self._workers_for(self._city, len(tours))
        refs = [ray.put(x) for x in (vantage, surface, reach)]
        return self._each(
            actors,
            [f"UAV {k + 1}'s tour" for k in range(len(tours))],
            lambda a, i: a.fly.remote(tours[i], *refs, params, keep_out, hazards),
            Stage.PATHS,
            run,
            fetch=True,
            sizes=[len(t) for t in tours],
        )

    def _each(
        self,
        actors,
        names: Sequence[str],
        submit,
        stage: Stage,
        run: StageRun,
        fetch: bool,
        sizes=None,
        counted: tuple[int, int] | None = None,
    ) -> list:
        """Every task on the next idle actor, the largest first (``sizes``: so no worker is
        left with a big one while the others wait at the stage's end); progress as each
        ends. With ``fetch`` the answers come back; without, their references (the data
        stays put). A task that raised, or whose worker died, ends the plan with its name.
        ``counted``: (tasks of the stage done before these, the stage's tasks), when the
        stage runs in several calls (bands)."""
        ray = self._ray
        out: list = [None] * len(names)
        order = range(len(names)) if sizes is None else sorted(range(len(names)), key=lambda i: -sizes[i])
        idle, pending, queue = list(actors), {}, list(order)
        before, total = counted or (0, len(names))
        done = before
        if before == 0:
            run.say(stage, 0, total)
        while queue or pending:
            while idle and queue:
                i, actor = queue.pop(0), idle.pop(0)
                refs = submit(actor, i)
                first = refs[0] if isinstance(refs, list) else refs
                pending[first] = (i, actor, refs)
            ready, _ = ray.wait(list(pending), num_returns=1)
            i, actor, refs = pending.pop(ready[0])
            try:
                value = ray.get(refs) if fetch else refs
                if not fetch:
                    ray.get(refs[1])  # the task's own failure shows here, not in a neighbour
            except ray.exceptions.RayError as exc:
                raise TaskFailedError(f"{names[i]} failed in {stage.label}: {_cause(exc)}") from exc
            out[i] = value
            idle.append(actor)
            done += 1
            run.say(stage, done, total)
        return out


def _check_listening(address: str, timeout_s: float = 3.0) -> None:
    """Refuse a HOST:PORT where nothing listens at once: Ray itself retries for minutes."""
    import socket

    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not port.isdigit():
        return  # "auto", "local" and the like: Ray's to resolve
    try:
        with socket.create_connection((host, int(port)), timeout=timeout_s):
            pass
    except OSError as exc:
        raise ConnectionError(f"nothing answers at {host}:{port} ({exc.strerror or exc})") from exc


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
        bytes_in=surface_bytes(surface, job.own)
        + surface_bytes(surface, len(job.window))
        + sky_point_bytes * borrowed,
        bytes_out=sky_point_bytes * job.own + answer,
    )
