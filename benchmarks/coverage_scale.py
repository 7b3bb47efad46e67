"""Coverage planning in tiles on Ray, beside the single-process plan (issue 21).

Run: .venv/bin/python benchmarks/coverage_scale.py [--moscow-half-m 150] [--singapore-box X0,Y0,X1,Y1]
     [--uavs 4] [--tile-m 100] [--workers 1,2] [--skip-moscow] [--skip-singapore]

1. Moscow Danilovsky (300 m x 300 m at 2 m, one UAV): the single-process plan and the
   tiled plan on 2 local workers, one run each, in this process: verified coverage, loop
   length, photos and the time of every stage, against the issue's bounds (coverage within
   0.5 percentage points, total loop length within 10 %).
2. Singapore CBD (a box of the bundled extract, local metres, at 2 m with 4 UAVs): the
   tiled plan on 1 and 2 local workers: wall time per stage, the speed-up (goal >= 1.7x on
   2 cores), each tile's size and cost, and the object-store traffic.
3. A projection from the measured per-tile cost: how many 2-core machines plan a
   100 km^2 city in 10 minutes (the tile phase scales with machines; the part run once per
   plan, and per UAV, is listed beside it, since it does not).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planning.city import load_city
from planning.coverage.params import CoverageParams
from planning.coverage.planner import plan_coverage
from planning.coverage.ray_tiles import RayTiles
from planning.coverage.stage import Stage

DATA = Path(__file__).resolve().parents[1] / "data"
TILED = (Stage.VISIBILITY, Stage.VIEWS)  # the stages that run per tile


def _loop_m(plan) -> float:
    return sum(u.length_m for u in plan.uavs)


def _photos(plan) -> int:
    return sum(len(u.vantage_points) for u in plan.uavs)


def _stages(plan) -> str:
    return ", ".join(f"{k} {v:.1f}" for k, v in plan.timing_s.items())


def _tiled(city, area, interval_m, uavs, workers, tile_m):
    start = time.perf_counter()
    with RayTiles(workers, tile_m=tile_m) as engine:
        ready = time.perf_counter()
        plan = plan_coverage(city, area, interval_m, uavs, CoverageParams(), None, engine)
    return plan, time.perf_counter() - ready, ready - start


def moscow(half_m: float, tile_m: float) -> None:
    city = load_city(DATA / "osm" / "moscow_danilovsky.osm")
    city.build_indexes()
    area = shapely.box(-half_m, -half_m, half_m, half_m)
    print(f"\n1. Moscow Danilovsky, {2 * half_m:.0f} m x {2 * half_m:.0f} m at 2 m, 1 UAV")
    start = time.perf_counter()
    single = plan_coverage(city, area, 2.0, 1, CoverageParams())
    single_s = time.perf_counter() - start
    tiled, tiled_s, ray_s = _tiled(city, area, 2.0, 1, 2, tile_m)
    print(f"{'':<22} {'coverage':>9} {'loop m':>8} {'photos':>7} {'plan s':>7}")
    for name, p, s in (("single process", single, single_s), ("tiled, 2 workers", tiled, tiled_s)):
        print(f"{name:<22} {p.coverage_fraction:9.2%} {_loop_m(p):8.0f} {_photos(p):7d} {s:7.1f}")
    d_cov = 100 * (tiled.coverage_fraction - single.coverage_fraction)
    d_len = 100 * (_loop_m(tiled) / _loop_m(single) - 1)
    print(f"  coverage {d_cov:+.2f} pp (bound: within 0.5 pp) -> {'ok' if abs(d_cov) <= 0.5 else 'OUTSIDE'}")
    print(f"  loop length {d_len:+.1f} % (bound: within 10 %) -> {'ok' if abs(d_len) <= 10 else 'OUTSIDE'}")
    for name, p in (("single", single), ("tiled", tiled)):
        loops = [
            f"{u.loop.length_m:.0f} m (tour widened x{u.loop.widened:g}, smoothing {u.loop.smoothing_m:g} m)"
            for u in p.uavs
        ]
        print(f"  {name} loop: {'; '.join(loops)}")
    print(f"  stages single (s): {_stages(single)}")
    print(f"  stages tiled  (s): {_stages(tiled)}; Ray start {ray_s:.1f} s, not counted")
    print(f"  {tiled.notes['tiles']}")


def singapore(box: tuple[float, float, float, float], uavs: int, tile_m: float, workers: list[int]) -> None:
    city = load_city(DATA / "osm" / "singapore_cbd_buildings.geojson")
    city.build_indexes()
    area = shapely.box(*box)
    near = city.tree.query(area, predicate="intersects")
    print(
        f"\n2. Singapore CBD, box x {box[0]:.0f}..{box[2]:.0f} m, y {box[1]:.0f}..{box[3]:.0f} m "
        f"({len(near)} of {len(city)} solids) at 2 m, {uavs} UAVs, tiles of {tile_m:g} m"
    )
    runs = {}
    for w in workers:
        plan, s, ray_s = _tiled(city, area, 2.0, uavs, w, tile_m)
        runs[w] = (plan, s)
        print(
            f"  {w} worker(s): {s:.1f} s (Ray start {ray_s:.1f} s, not counted); coverage "
            f"{plan.coverage_fraction:.2%} of {int(plan.reachable.sum())} reachable points, "
            f"{_photos(plan)} photos, loops {_loop_m(plan):.0f} m, feasible {plan.feasible}"
        )
        print(f"    stages (s): {_stages(plan)}")
    if len(runs) >= 2:
        lo, hi = min(runs), max(runs)
        print(
            f"  speed-up {lo} -> {hi} workers: {runs[lo][1] / runs[hi][1]:.2f}x overall "
            "(goal >= 1.7x on 2 cores); "
            + ", ".join(
                f"{st.value} {runs[lo][0].timing_s[st] / runs[hi][0].timing_s[st]:.2f}x"
                for st in (*TILED, Stage.PATHS)
            )
        )
    plan = runs[max(runs)][0]
    tiles = plan.tiles
    print(f"  {plan.notes['tiles']}")
    print(
        f"  {'tile':<48} {'own':>7} {'window':>7} {'views':>6} {'sky s':>6} {'views s':>7} "
        f"{'in MB':>6} {'out MB':>6}"
    )
    for t in tiles:
        views_s = sum(v for k, v in t.task_s.items() if k != Stage.VISIBILITY)
        print(
            f"  {t.name:<48} {t.own_points:7d} {t.window_points:7d} {t.chosen:6d} "
            f"{t.task_s[Stage.VISIBILITY]:6.1f} {views_s:7.1f} "
            f"{t.bytes_in / 1e6:6.1f} {t.bytes_out / 1e6:6.1f}"
        )
    project(plan, area, tile_m, runs[min(runs)][0])


def project(plan, area, tile_m: float, one_worker) -> None:
    """Machines for a 100 km^2 city in 10 minutes, from this plan's per-tile cost."""
    tiles = plan.tiles
    task_s = [sum(v for v in t.task_s.values()) for t in tiles]
    km2 = area.area / 1e6
    per_km2 = sum(task_s) / km2
    serial = sum(
        one_worker.timing_s[s] for s in (Stage.SAMPLING, Stage.MERGE, Stage.SEQUENCING, Stage.VERIFICATION)
    )
    paths = one_worker.timing_s[Stage.PATHS]
    city_km2, budget_s, cores = 100.0, 600.0, 2
    city_task_s = per_km2 * city_km2
    machines = city_task_s / (budget_s * cores)
    traffic = sum(t.bytes_in + t.bytes_out for t in tiles) / km2
    print("\n3. Projection to a 100 km^2 city, 10 minutes, 2-core machines")
    print(
        f"  measured: {len(tiles)} tiles of {tile_m:g} m over {km2:.3f} km^2, task time per tile median "
        f"{statistics.median(task_s):.1f} s (min {min(task_s):.1f}, max {max(task_s):.1f}); "
        f"{per_km2:,.0f} task-seconds per km^2"
    )
    print(
        f"  100 km^2: {city_km2 * 1e6 / tile_m**2:,.0f} tiles, {city_task_s / 3600:,.1f} task-hours -> "
        f"{np.ceil(machines):.0f} machines of {cores} cores to finish the tiles in {budget_s / 60:.0f} min"
    )
    print(
        f"  object store: {traffic / 1e9:.2f} GB per km^2 moved "
        f"({traffic * city_km2 / 1e12:.2f} TB for the city, spread over the machines' links)"
    )
    print(
        f"  not divided by machines: sampling, merge, sequencing and verification here took {serial:.1f} s "
        f"and the paths {paths:.1f} s on one worker (per UAV they run in parallel); at city scale these grow "
        "with the surface and the vantage set and must be tiled too before the 10 minutes hold"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--moscow-half-m", type=float, default=150.0)
    ap.add_argument("--singapore-box", default="-800,200,-400,600", help="x0,y0,x1,y1 local metres")
    ap.add_argument("--uavs", type=int, default=4)
    ap.add_argument("--tile-m", type=float, default=100.0)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--skip-moscow", action="store_true")
    ap.add_argument("--skip-singapore", action="store_true")
    args = ap.parse_args()
    if not args.skip_moscow:
        moscow(args.moscow_half_m, args.tile_m)
    if not args.skip_singapore:
        box = tuple(float(v) for v in args.singapore_box.split(","))
        singapore(box, args.uavs, args.tile_m, [int(w) for w in args.workers.split(",")])


if __name__ == "__main__":
    main()
