"""A coverage area cut into tiles with honest seams, the work one tile is, and the tiles'
vantage sets merged into one cover.

A tile owns the surface points inside its square. Its *window* adds the points of an
overlap around it as wide as a camera can stand off horizontally from its target at the
cruise height (``overlap_m``): a point near a seam gets views from cameras over the
neighbour's ground, and a view is scored on everything it images on both sides. Only the
tile's own points must be covered by its set; the merge then drops every view whose points
the others already image, so a point seen from a neighbour's vantage point counts once.

Each point's sky (``Horizon``) is cast once, by the tile that owns it; a window borrows
its neighbours' skies for the overlap instead of casting them again. The work functions
here are plain Python: ``ray_tiles`` runs them on a cluster, a test can run them anywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import shapely

from planning.coverage.camera import imaged, reachable
from planning.coverage.hazard import KeepOut
from planning.coverage.horizon import Horizon
from planning.coverage.params import CameraParams, CoverageParams
from planning.coverage.stage import StageRun
from planning.coverage.surface import SurfacePoints
from planning.coverage.vantage_set import VantageSet, find_vantage_set
from planning.errors import InputError
from planning.visibility import SightLines


@dataclass(frozen=True)
class Tile:
    index: int
    row: int
    col: int
    bounds_m: tuple[float, float, float, float]  # x0, y0, x1, y1 of the square it owns

    @property
    def name(self) -> str:
        x0, y0, x1, y1 = self.bounds_m
        where = f"x {x0:.0f}..{x1:.0f} m, y {y0:.0f}..{y1:.0f} m"
        return f"tile {self.index} (row {self.row}, col {self.col}; {where})"


@dataclass(frozen=True)
class TileGrid:
    tiles: list[Tile]
    owner: np.ndarray  # (N,) the tile index of every surface point
    overlap_m: float

    def own(self, tile: Tile) -> np.ndarray:
        """Global ids of the points ``tile`` owns."""
        return np.flatnonzero(self.owner == tile.index)


def overlap_m(cruise_m: float, ground_m: float, cam: CameraParams) -> float:
    """How far from its target a camera at the cruise height can stand, horizontally: the
    cruise height over the lowest ground times tan(alpha_max), within the camera's range."""
    return float(
        min(cam.range_max_m, max(cruise_m - ground_m, 0.0) * math.tan(math.radians(cam.alpha_max_deg)))
    )


def split_area(area: shapely.Polygon, surface: SurfacePoints, tile_m: float, overlap: float) -> TileGrid:
    """Squares of ``tile_m`` over the area's bounds; a square owning no point is left out."""
    if tile_m <= 0:
        raise InputError(f"the tile size {tile_m:g} m must be positive")
    x0, y0, x1, y1 = area.bounds
    cols, rows = max(math.ceil((x1 - x0) / tile_m), 1), max(math.ceil((y1 - y0) / tile_m), 1)
    c = np.clip(((surface.xyz_m[:, 0] - x0) // tile_m).astype(int), 0, cols - 1)
    r = np.clip(((surface.xyz_m[:, 1] - y0) // tile_m).astype(int), 0, rows - 1)
    cell = r * cols + c
    tiles, owner = [], np.full(len(surface), -1)
    for k in np.unique(cell):
        row, col = divmod(int(k), cols)
        box = (x0 + col * tile_m, y0 + row * tile_m, x0 + (col + 1) * tile_m, y0 + (row + 1) * tile_m)
        owner[cell == k] = len(tiles)
        tiles.append(Tile(len(tiles), row, col, box))
    return TileGrid(tiles, owner, overlap)


@dataclass(frozen=True)
class TileJob:
    """What one tile's stages I and II need besides the surface and the skies."""

    tile: Tile
    window: np.ndarray  # global ids of the window's points: the tile's own first
    own: int  # how many of ``window`` the tile owns
    sources: tuple[tuple[int, np.ndarray], ...]  # (tile, indices into its own points), in window order
    cruise_m: float
    params: CoverageParams
    hazards: np.ndarray
    keep_out: KeepOut | None


def tile_jobs(grid: TileGrid, surface: SurfacePoints, cruise_m, params, hazards, keep_out) -> list[TileJob]:
    """One job per tile; its overlap borrows the skies of the tiles that own those points.
    Only tiles within the overlap's reach are looked at: a city's thousands of tiles are
    not each compared with every other."""
    xy = surface.xyz_m[:, :2]
    owned = [grid.own(t) for t in grid.tiles]
    d = grid.overlap_m
    by_cell = {(t.row, t.col): t for t in grid.tiles}
    jobs = []
    for t in grid.tiles:
        x0, y0, x1, y1 = t.bounds_m
        reach = math.ceil(d / (x1 - x0))  # tiles this many rows or columns off can hold window points
        sources, window = [(t.index, np.arange(len(owned[t.index])))], [owned[t.index]]
        for dr in range(-reach, reach + 1):
            for dc in range(-reach, reach + 1):
                u = by_cell.get((t.row + dr, t.col + dc))
                if u is None or u is t:
                    continue
                p = xy[owned[u.index]]
                near = (p[:, 0] >= x0 - d) & (p[:, 0] < x1 + d) & (p[:, 1] >= y0 - d) & (p[:, 1] < y1 + d)
                local = np.flatnonzero(near)
                if len(local):
                    sources.append((u.index, local))
                    window.append(owned[u.index][local])
        jobs.append(
            TileJob(
                t,
                np.concatenate(window),
                len(owned[t.index]),
                tuple(sources),
                cruise_m,
                params,
                hazards,
                keep_out,
            )
        )
    return jobs


@dataclass(frozen=True)
class TileVantage:
    """One tile's answer: its vantage set in global point ids, and what each view images."""

    tile: Tile
    found: VantageSet  # views' targets are global ids
    covers: list[np.ndarray]  # per view, the global ids of the window points it images
    reach: np.ndarray  # (own,) bool: which of the tile's own points a camera can image
    timing_s: dict[str, float]
    window_points: int


def tile_sky(sight: SightLines, surface: SurfacePoints, step_deg: float) -> np.ndarray:
    """The visibility stage of the points a tile owns: their skies (float32)."""
    return Horizon(surface.xyz_m, surface.normal, sight, step_deg).t_hit


def tile_vantage(job: TileJob, window: SurfacePoints, *skies: np.ndarray) -> TileVantage:
    """Stages I and II of one tile: views for its own reachable points, scored over the
    whole window, a set covering its own points, levelled at the common cruise height.
    The random stream is the tile's own, so the answer is the same on any worker."""
    sky = np.concatenate([s[local] for s, (_, local) in zip(skies, job.sources, strict=True)])
    p = job.params
    horizon = Horizon.of_hits(window.xyz_m, window.normal, sky, p.horizon_step_deg)
    run = StageRun()
    reach = reachable(window, horizon, p.camera)
    own = np.zeros(len(window), bool)
    own[: job.own] = True
    rng = np.random.default_rng([p.seed, job.tile.index])
    found = find_vantage_set(
        window, horizon, reach, p, rng, job.hazards, job.cruise_m, job.keep_out, run, own
    )
    covers = []
    if found.views:
        pos = np.array([v.position_m for v in found.views])
        axes = np.array([v.axis for v in found.views])
        covers = [job.window[np.flatnonzero(row)] for row in imaged(pos, axes, window, horizon, p.camera)]
    views = [replace(v, target=int(job.window[v.target])) for v in found.views]
    return TileVantage(
        job.tile, replace(found, views=views), covers, reach[: job.own], run.timer.as_dict(), len(window)
    )


def merge_vantage(results: list[TileVantage], points: int) -> tuple[VantageSet, int]:
    """The tiles' sets as one cover, and how many views it dropped: a view goes when every
    point it images is imaged by another kept view (the smallest first), so a seam imaged
    from both sides keeps one side's view, never none."""
    views = [v for r in results for v in r.found.views]
    covers = [c for r in results for c in r.covers]
    counts = np.bincount(np.concatenate(covers), minlength=points) if covers else np.zeros(points, int)
    keep = np.ones(len(views), bool)
    for j in sorted(range(len(views)), key=lambda j: (len(covers[j]), j)):
        c = covers[j]
        if len(c) and counts[c].min() >= 2:
            keep[j] = False
            counts[c] -= 1
    how = sorted({r.found.how for r in results if r.found.views})
    kept = [v for v, k in zip(views, keep, strict=True) if k]
    merged = VantageSet(kept, sum(r.found.candidates for r in results), f"per tile: {', '.join(how)}")
    return merged, int((~keep).sum())


@dataclass(frozen=True)
class TileReport:
    """What one tile cost and sent, for the plan's report and the scaling projection."""

    name: str
    own_points: int
    window_points: int
    candidates: int
    chosen: int
    task_s: dict[str, float]  # seconds in the worker per stage (visibility, stage1_views, ...)
    bytes_in: int  # put in the object store for it: its window's surface and borrowed skies
    bytes_out: int  # its sky and its answer

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "own_points": self.own_points,
            "window_points": self.window_points,
            "candidates": self.candidates,
            "chosen": self.chosen,
            "task_s": {k: round(v, 3) for k, v in self.task_s.items()},
            "bytes_in": self.bytes_in,
            "bytes_out": self.bytes_out,
        }


@dataclass(frozen=True)
class TiledVantage:
    """Stages 2-4 of a tiled plan, as the planner's back half takes them."""

    found: VantageSet
    reach: np.ndarray  # (N,) bool over the whole surface
    tiles: tuple[TileReport, ...]
    dropped: int  # views the merge found redundant across seams
    workers: int
    shared_bytes: int  # put in the object store once for all tiles (the city mesh)
    sky_bands: int = 1  # runs of tiles whose skies were cast and freed together (``sky_bands``)
    skies_held_bytes: int = 0  # the most skies the store held at once

    def describe(self) -> str:
        moved = self.shared_bytes + sum(t.bytes_in + t.bytes_out for t in self.tiles)
        return (
            f"{len(self.tiles)} tiles on {self.workers} workers; {len(self.found.views)} vantage points "
            f"after {self.dropped} seam duplicates dropped; object store {moved / 1e6:.1f} MB moved, "
            f"skies {self.skies_held_bytes / 1e6:.1f} MB held at most ({self.sky_bands} "
            f"band{'s' if self.sky_bands != 1 else ''})"
        )


def surface_bytes(s: SurfacePoints, points: int | None = None) -> int:
    """Bytes ``points`` of ``s``'s points take (all of them by default), without copying."""
    arrays = (s.xyz_m, s.normal, s.kind, s.building)
    per_point = sum(a.itemsize * int(np.prod(a.shape[1:])) for a in arrays)
    return per_point * (len(s.xyz_m) if points is None else points)
