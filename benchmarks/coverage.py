"""Coverage planning beside the thesis's chapter-2 figures, and beside a survey lawnmower.

Run: .venv/bin/python benchmarks/coverage.py [--district-half-m 150] [--pso-points 200]

1. Stage I, PSO vs brute force (tables 2.3, 2.4): on the 20 m x 20 m city, one view per
   surface point for a random subset of points (the thesis ran every point), time per
   point and average fitness, with and without hazards. Brute force at n = 16 and 32.
2. The 20 m x 20 m city end to end (table 2.9): vantage points, path length, coverage for
   1 and 2 UAVs, with and without hazards.
3. The complex city on uneven terrain (table 2.10).
4. A real district (Moscow Danilovsky, 300 m x 300 m at 2 m sampling): coverage,
   vantage points, path length and the time of every stage.
5. Peer comparison: a lawnmower survey as QGroundControl's Survey flies it - parallel
   tracks at the plan's altitude, a nadir camera with the same 45-degree view and 70 %
   side overlap, photos every 30 % of the footprint along track - cut to the same path
   length as the plan, scored by the same exact verification, façades included.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planning.city import load_city
from planning.coverage.horizon import Horizon, scene_mesh
from planning.coverage.params import CoverageParams, PsoParams
from planning.coverage.planner import plan_coverage
from planning.coverage.scenario import load_scenario
from planning.coverage.surface import FACADE, GROUND, ROOF, sample_surface
from planning.coverage.verify import verified_coverage
from planning.coverage.view_search import ViewFitness, brute_force_view, pso_view
from planning.visibility import SightLines

DATA = Path(__file__).resolve().parents[1] / "data"
TABLE_2_3 = {"PSO": (16.7, 1.6), "BFS n=16 (1182)": (768.5, 21.8), "BFS n=32 (4687)": (19598, 491.8)}
TABLE_2_4 = {"PSO": (15.81, 76.09), "BFS n=16 (1182)": (15.64, 62.31), "BFS n=32 (4687)": (15.65, 62.76)}
TABLE_2_9 = {(1, False): (6, 24), (2, False): (7, 48), (1, True): (6, 54), (2, True): (7, 82)}
TABLE_2_10 = {False: (15, 62, 334), True: (16, 91, 1007)}


def stage1_comparison(points: int) -> None:
    sc = load_scenario(DATA / "scenarios" / "thesis_20m.toml")
    surface = sample_surface(sc.city, sc.area, sc.interval_m)
    hz = Horizon(surface.xyz_m, surface.normal, SightLines(scene_mesh(sc.city)))
    cam = CoverageParams().camera
    rng = np.random.default_rng(0)
    subset = rng.choice(len(surface), min(points, len(surface)), replace=False)
    radii = rng.uniform(cam.range_min_m, 60.0, len(subset))
    hazards = [h.position_m for h in sc.hazards]
    print(f"\n1. Stage I on the 20 m city: {len(subset)} of {len(surface)} surface points")
    print(
        f"{'method':<18} {'s/point':>9} {'s (all pts)':>11} {'thesis s':>10}  "
        f"{'avg fitness':>11} {'thesis':>7}"
    )
    for hazard in (False, True):
        fit = ViewFitness(surface, hz, cam, hazards if hazard else None)
        print(f"  {'with hazard' if hazard else 'no hazard'}")
        for name, run in (
            ("PSO", lambda i, r, f=fit: pso_view(f, int(i), r, PsoParams(), np.random.default_rng(int(i)))),
            ("BFS n=16 (1182)", lambda i, r, f=fit: brute_force_view(f, int(i), r, 16)),
            ("BFS n=32 (4687)", lambda i, r, f=fit: brute_force_view(f, int(i), r, 32)),
        ):
            t = time.perf_counter()
            views = [run(i, r) for i, r in zip(subset, radii, strict=True)]
            per = (time.perf_counter() - t) / len(subset)
            f = np.mean([v.fitness for v in views])
            col = 1 if hazard else 0
            label = f"{name.split(' (')[0]} ({views[0].evaluations})" if name != "PSO" else "PSO"
            print(
                f"{label:<18} {per:9.4f} {per * len(surface):11.1f} {TABLE_2_3[name][col]:10.1f}  "
                f"{f:11.2f} {TABLE_2_4[name][col]:7.2f}"
            )
    print("  (the thesis's fitness is eq. 2-3 on its own sampling; a radius is drawn per point in 10-60 m)")


def describe(plan) -> tuple[int, float]:
    return sum(len(u.vantage_points) for u in plan.uavs), sum(u.length_m for u in plan.uavs)


def small_cities() -> None:
    sc = load_scenario(DATA / "scenarios" / "thesis_20m.toml")
    print("\n2. The 20 m x 20 m city end to end (table 2.9)")
    print(
        f"{'UAVs':>4} {'hazard':>7} {'vantage pts':>11} {'thesis':>6} {'path m':>8} {'thesis':>6} "
        f"{'coverage':>9} {'limits':>7} {'total s':>8}"
    )
    for hazard in (False, True):
        city = sc.city if hazard else replace(sc.city, hazards=())
        for k in (1, 2):
            t = time.perf_counter()
            plan = plan_coverage(city, sc.area, sc.interval_m, k)
            dt = time.perf_counter() - t
            n, length = describe(plan)
            tv, tl = TABLE_2_9[(k, hazard)]
            print(
                f"{k:4d} {hazard!s:>7} {n:11d} {tv:6d} {length:8.0f} {tl:6d} {plan.coverage_fraction:9.2%} "
                f"{'ok' if plan.feasible else 'NOT MET':>7} {dt:8.2f}"
            )
    cc = load_scenario(DATA / "scenarios" / "complex_city.toml")
    print("\n3. The complex city on uneven terrain, one UAV (table 2.10)")
    print(
        f"{'hazard':>7} {'vantage pts':>11} {'thesis':>6} {'path m':>8} {'thesis':>6} {'coverage':>9} "
        f"{'unreach':>7} {'total s':>8} {'thesis s':>8}"
    )
    for hazard in (False, True):
        city = cc.city if hazard else replace(cc.city, hazards=())
        t = time.perf_counter()
        plan = plan_coverage(city, cc.area, cc.interval_m, 1)
        dt = time.perf_counter() - t
        n, length = describe(plan)
        tv, tl, ts = TABLE_2_10[hazard]
        print(
            f"{hazard!s:>7} {n:11d} {tv:6d} {length:8.0f} {tl:6d} {plan.coverage_fraction:9.2%} "
            f"{plan.unreachable_points:7d} {dt:8.2f} {ts:8d}"
        )
    print("  (thesis path lengths of 24-91 m cannot be flown by a fixed-wing with a 10 m turn radius;")
    print("   Vantage's loops are checked for turn radius, climb, clearance and separation)")


def lawnmower(
    area, altitude_m: float, length_m: float, ground_m: float, cam
) -> tuple[np.ndarray, np.ndarray]:
    """QGC-Survey-like photos: tracks across the area's bounds, spaced for 70 % side overlap,
    a frame every 30 % of the footprint, nadir; cut at ``length_m`` of track + turns."""
    height = altitude_m - ground_m
    foot = 2 * height * np.tan(np.radians(cam.aov_deg / 2))
    spacing, trigger = foot * 0.3, foot * 0.3
    x0, y0, x1, y1 = area.bounds
    ys = np.arange(y0 + spacing / 2, y1, spacing)
    photos, flown = [], 0.0
    for k, y in enumerate(ys):
        xs = np.arange(x0, x1 + 1e-9, trigger)
        xs = xs if k % 2 == 0 else xs[::-1]
        for i, x in enumerate(xs):
            if i:
                flown += trigger
            if flown > length_m:
                break
            photos.append((x, y, altitude_m))
        flown += spacing
        if flown > length_m:
            break
    p = np.array(photos)
    return p, np.tile([0.0, 0.0, -1.0], (len(p), 1))


def district(half_m: float) -> None:
    city = load_city(DATA / "osm" / "moscow_danilovsky.osm")
    area = shapely.box(-half_m, -half_m, half_m, half_m)
    params = replace(CoverageParams(), horizon_step_deg=4.0)
    print(
        f"\n4. District: Moscow Danilovsky, {2 * half_m:.0f} m x {2 * half_m:.0f} m at 2 m sampling, one UAV"
    )
    t = time.perf_counter()
    plan = plan_coverage(city, area, 2.0, 1, params)
    dt = time.perf_counter() - t
    n, length = describe(plan)
    s = plan.surface
    print(
        f"  surface points {len(s)} (ground {int((s.kind == GROUND).sum())}, "
        f"roofs {int((s.kind == ROOF).sum())}, "
        f"facades {int((s.kind == FACADE).sum())}); unreachable {plan.unreachable_points}"
    )
    print(
        f"  verified coverage {plan.coverage_fraction:.2%} of the reachable surface; {n} photos; "
        f"loop {length:.0f} m; "
        f"limits {'ok' if plan.feasible else 'NOT MET'}; {dt:.1f} s total (goal < 120 s)"
    )
    print("  stages (s): " + ", ".join(f"{k} {v:.1f}" for k, v in plan.timing_s.items() if k != "total"))
    for k, v in plan.notes.items():
        print(f"  {k}: {v}")
    cruise = float(np.median(plan.uavs[0].loop.samples_m[:, 2]))
    pos, axes = lawnmower(area, cruise, length, 0.0, params.camera)
    sight = SightLines(scene_mesh(city))
    t = time.perf_counter()
    seen = verified_coverage(pos, axes, s, sight, params.camera).any(axis=0)
    print(
        f"\n5. Lawnmower at {cruise:.0f} m, nadir camera, same path length ({length:.0f} m), "
        f"{len(pos)} photos "
        f"(scored in {time.perf_counter() - t:.1f} s)"
    )
    print(f"{'':<12} {'all':>8} {'ground':>8} {'roofs':>8} {'facades':>8}")
    for name, cov in (("Vantage", plan.covered), ("lawnmower", seen)):
        parts = [cov[plan.reachable & (s.kind == k)].mean() for k in (GROUND, ROOF, FACADE)]
        print(f"{name:<12} {cov[plan.reachable].mean():8.1%} " + " ".join(f"{p:8.1%}" for p in parts))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--pso-points", type=int, default=200)
    ap.add_argument("--district-half-m", type=float, default=150.0)
    args = ap.parse_args()
    stage1_comparison(args.pso_points)
    small_cities()
    district(args.district_half_m)


if __name__ == "__main__":
    main()
