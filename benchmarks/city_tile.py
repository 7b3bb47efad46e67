"""The whole Singapore CBD in tiles, sized and costed from a few of its own tiles (issue 21).

Run: .venv/bin/python benchmarks/city_tile.py [--tiles 3] [--tile-m 100] [--horizon-step-deg 3]

The whole extract at 2 m is too much for this 2-core machine in one sitting, so this
measures what it would be, from the plan's own work functions:
1. the whole surface sampled (every solid, ground, roofs, walls) and cut into the tiles
   and windows a tiled plan would use at the city's cruise height: points, windows, the
   skies' size and how the store would hold them in bands (``sky_bands``);
2. a few tiles run as a worker runs them, one core each (``tile_sky`` on the tile's own
   points; ``tile_vantage`` on its window, with the window's other skies cast beforehand
   on both cores, untimed): seconds per own point for the skies, and the views' seconds
   against the tile's size as the scheduler counts it (own + window / 4);
3. the whole CBD's tile work projected from them, on 1 and on 2 workers.

The paths and the verification are not in the projection (they run once per plan, the
paths per UAV); the printed figure is the tiles' share, the part a cluster divides.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planning.city import load_city
from planning.coverage.hazard import hazard_positions
from planning.coverage.horizon import Horizon, scene_mesh
from planning.coverage.params import CoverageParams
from planning.coverage.planner import cruise_altitude
from planning.coverage.sky_bands import sky_bands
from planning.coverage.sky_memory import physical_memory_bytes
from planning.coverage.surface import GROUND, ROOF, sample_surface
from planning.coverage.tiles import overlap_m, split_area, tile_jobs, tile_sky, tile_vantage
from planning.visibility import SightLines

DATA = Path(__file__).resolve().parents[1] / "data"
COPIES = 3  # how many times this script holds a window's skies while it runs the tile


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--tiles", type=int, default=3, help="tiles to run: the smallest, median and largest windows"
    )
    ap.add_argument("--tile-m", type=float, default=100.0)
    ap.add_argument("--interval-m", type=float, default=2.0)
    ap.add_argument("--horizon-step-deg", type=float, default=3.0)
    args = ap.parse_args()
    import open3d as o3d

    params = CoverageParams(horizon_step_deg=args.horizon_step_deg)
    city = load_city(DATA / "osm" / "singapore_cbd_buildings.geojson")
    city.build_indexes()
    area = shapely.box(*city.bounds_m)
    start = time.perf_counter()
    surface = sample_surface(city, area, args.interval_m)
    sampled_s = time.perf_counter() - start
    x0, y0, x1, y1 = area.bounds
    print(
        f"1. Singapore CBD, the whole extract: {len(city)} solids, {x1 - x0:,.0f} m x {y1 - y0:,.0f} m "
        f"({area.area / 1e6:.2f} km^2) at {args.interval_m:g} m"
    )
    kinds = {name: int((surface.kind == k).sum()) for name, k in (("ground", GROUND), ("roof", ROOF))}
    kinds["wall"] = len(surface) - sum(kinds.values())
    print(
        f"  {len(surface):,} surface points ({', '.join(f'{v:,} {k}' for k, v in kinds.items())}), "
        f"sampled in {sampled_s:.1f} s"
    )
    cruise = cruise_altitude(city, area, params)
    ground = float(surface.xyz_m[:, 2].min())
    overlap = overlap_m(cruise, ground, params.camera)
    grid = split_area(area, surface, args.tile_m, overlap)
    jobs = tile_jobs(grid, surface, cruise, params, hazard_positions(city), None)
    own = np.array([j.own for j in jobs])
    window = np.array([len(j.window) for j in jobs])
    per_point = Horizon.sky_bytes(params.horizon_step_deg)
    print(
        f"  cruise {cruise:.0f} m, so the overlap is {overlap:.0f} m; {len(jobs)} tiles of {args.tile_m:g} m "
        f"own {int(np.median(own)):,} points (median; max {own.max():,}), windows hold "
        f"{int(np.median(window)):,} (median; max {window.max():,})"
    )
    skies = len(surface) * per_point
    print(f"  skies: {per_point / 1e3:.1f} KB a point, {skies / 1e9:.1f} GB for the whole surface")
    sizes = [j.own * per_point for j in jobs]
    sources = [[u for u, _ in j.sources] for j in jobs]
    biggest = max(sum(sizes[u] for u in s) for s in sources)
    for budget in (4e9, 8e9, 16e9):
        bands = sky_bands(sources, sizes, int(budget))
        held = max(b.live_bytes for b in bands)
        narrow = sum(1 for b in bands if len(b.views) == 1)
        print(
            f"  budget {budget / 1e9:.0f} GB: {len(bands)} bands, {held / 1e9:.1f} GB held at most, "
            f"{narrow} bands of a single tile (the largest window alone borrows {biggest / 1e9:.1f} GB)"
        )

    print(f"\n2. {args.tiles} tiles as a worker runs them (one core)")
    order = np.argsort(window)
    picks = sorted({int(order[round(q * (len(order) - 1))]) for q in np.linspace(0, 1, args.tiles)})
    sight = SightLines(scene_mesh(city))
    rows = []
    memory = physical_memory_bytes()
    for t in picks:
        job = jobs[t]
        need = len(job.window) * per_point
        if COPIES * need > 0.8 * memory:
            # here the window's skies are held three times (the tile's own, the rest, and the
            # window's concatenation in tile_vantage); at 3 deg the largest window was killed
            # by the kernel at 24 GB
            print(
                f"  {job.tile.name}: window {len(job.window):,} points, {need / 1e9:.1f} GB of skies, "
                f"{COPIES} times over: more than this machine's {memory / 2**30:.0f} GiB holds, not run"
            )
            continue
        win = surface.subset(job.window)
        o3d.utility.set_max_threads(1)
        start = time.perf_counter()
        own_sky = tile_sky(sight, surface.subset(job.window[: job.own]), params.horizon_step_deg)
        sky_s = time.perf_counter() - start
        o3d.utility.set_max_threads(2)
        rest = tile_sky(sight, surface.subset(job.window[job.own :]), params.horizon_step_deg)
        o3d.utility.set_max_threads(1)
        start = time.perf_counter()
        # the window's skies as one array, as if one tile owned them all (the worker gets
        # them per source tile; the arrays and the answer are the same)
        whole = replace(job, sources=((job.tile.index, np.arange(len(job.window))),))
        answer = tile_vantage(whole, win, np.concatenate([own_sky, rest]))
        views_s = time.perf_counter() - start
        size = job.own + len(job.window) / 4
        rows.append((job.own, sky_s, size, views_s))
        print(
            f"  {job.tile.name}: own {job.own:,}, window {len(job.window):,}; skies {sky_s:.1f} s "
            f"({1e3 * sky_s / max(job.own, 1):.2f} ms a point), views and selection {views_s:.1f} s "
            f"({len(answer.found.views)} views)"
        )
        del own_sky, rest, win

    if not rows:
        return
    print("\n3. The whole CBD's tile work, projected from those tiles")
    sky_per_point = statistics.median(s / max(o, 1) for o, s, _, _ in rows)
    views_per_size = statistics.median(v / z for _, _, z, v in rows)
    sky_total = sky_per_point * own.sum()
    views_total = views_per_size * float((own + window / 4).sum())
    print(
        f"  skies {sky_per_point * 1e3:.2f} ms a point x {own.sum():,} points = {sky_total / 3600:.2f} h; "
        f"views {views_per_size * 1e3:.2f} ms per size unit x {(own + window / 4).sum():,.0f} = "
        f"{views_total / 3600:.2f} h"
    )
    total = sky_total + views_total
    print(
        f"  tile work {total / 3600:.2f} task-hours: {total / 3600:.2f} h on 1 worker, "
        f"{total / 7200:.2f} h on 2 (with a perfect split); per km^2 {total / (area.area / 1e6):,.0f} task-s"
    )


if __name__ == "__main__":
    main()
