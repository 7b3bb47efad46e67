"""Landing-check speed per stage beside the thesis's table 4.2.

Run: .venv/bin/python benchmarks/landing_speed.py

Simulated scans of a synthetic block (the tilting 2D LiDAR of gcs.sim.lidar at the
angular step that gives each size), checked end to end by perception.check_landing.
Thesis (table 4.2, C++ on a 2013 laptop): 8,725 points in 0.74 s and 33,609 in 0.99 s,
0.70-0.74 s of it in matching. Goals: 33.6k under 0.1 s, 1M under 2 s. Each size is run
once to warm up, then 7 times; the medians are printed.

Then, in the same run, real airborne patches (``benchmarks/airborne_patches.py``: AHN3
Delft, 20,000-35,000 points around a point on a roof, no sensor position) checked against
the bare BGT footprints with the eaves' overhang, each run once to warm up and then 5
times; each patch's median is printed, and the median over the patches. Goal: under 0.1 s.

Last, in the same run, the first check in a process: for each of a few patches, two fresh
processes load the map and the cloud, one checks at once (cold), the other rehearses
first (``perception.rehearsal``, as ``vantage run`` does while the vehicle flies the
approach); each then checks five times more for its warm median. Goal: the first check
within 1.2 times the warm median.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.airborne_patches import DELFT_OVERHANG_M, AirborneScene, draw_patch
from gcs.sim.lidar import Drift, LidarParams, simulate_scan
from perception.params import ContourParams, FilterParams
from perception.pipeline import LandingCheckParams, check_landing
from perception.rehearsal import rehearse
from tests.perception.test_matching import CITY

THESIS = {8725: 0.74, 33609: 0.99}
REPEATS = 7  # the median of these runs is printed
PATCHES, PATCH_REPEATS = 9, 5


def scan_of_size(n: int, seed: int = 0):
    hover = (1.0, -1.0, 24.0)
    drift = Drift(17.0, -23.0, 141.0)
    # points grow with scan time x beams; pick the scan length that reaches n
    p = LidarParams(angular_step_deg=0.25, scan_s=4.0)
    scan = simulate_scan(CITY, hover, drift, p, seed=seed)
    reps = max(1, int(np.ceil(n / len(scan.xyz_vehicle))))
    if reps > 1:
        p = LidarParams(angular_step_deg=0.25, scan_s=4.0 * reps)
        scan = simulate_scan(CITY, hover, drift, p, seed=seed)
    idx = np.random.default_rng(seed).choice(
        len(scan.xyz_vehicle), size=min(n, len(scan.xyz_vehicle)), replace=False
    )
    return scan.xyz_vehicle[idx], drift.to_vehicle(np.array([hover]))[0]


def timed(repeats: int, check):
    """(median seconds, median ms per stage as text, the last report) of ``repeats`` runs."""
    check()  # warm-up
    totals, timings = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        r = check()
        totals.append(time.perf_counter() - t)
        timings.append(r.timing_s)
    stages = ", ".join(
        f"{k} {np.median([t[k] for t in timings]) * 1000:.0f}" for k in r.timing_s if k != "total"
    )
    return float(np.median(totals)), stages, r


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument(
        "--sizes", type=int, nargs="*", default=[8725, 33609, 300_000, 1_000_000], help="simulated scan sizes"
    )
    ap.add_argument("--first-check-patches", type=int, default=3, help="patches for the first-check part")
    ap.add_argument("--first-check-child", nargs=2, metavar=("SEED", "MODE"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.first_check_child:
        first_check_child(int(args.first_check_child[0]), args.first_check_child[1])
        return
    params = LandingCheckParams(filters=FilterParams(altitude_min_m=5, altitude_max_m=20))
    zone = [np.array([[-0.5, -0.5], [1.5, -0.5], [1.5, 1.5], [-0.5, 1.5]])]
    print("simulated scans of the synthetic block:")
    print(f"{'points':>9} {'total s':>8} {'thesis s':>9}  stages (ms)   accepted")
    for n in args.sizes:
        xyz, sensor = scan_of_size(n)
        total, stages, r = timed(
            REPEATS, lambda x=xyz, s=sensor: check_landing(x, CITY, zone, (4.0, 2.0), s, params)
        )
        thesis = f"{THESIS[n]:.2f}" if n in THESIS else "-"
        print(f"{len(xyz):9d} {total:8.3f} {thesis:>9}  {stages}   {r.match.accepted if r.match else None}")
    print("\nreal airborne patches (AHN3 Delft, bare BGT footprints, no sensor position):")
    print(f"{'points':>9} {'total s':>8}  stages (ms)   accepted")
    real = LandingCheckParams(
        filters=FilterParams(altitude_min_m=2.0, altitude_max_m=20.0),
        contour=ContourParams(map_overhang_m=DELFT_OVERHANG_M),
    )
    scene = AirborneScene.load("bgt")
    medians = []
    for seed in range(PATCHES):
        patch = draw_patch(scene, np.random.default_rng((seed, 7)))
        box = [patch.centre_xy + 1.5 * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])]
        total, stages, r = timed(
            PATCH_REPEATS,
            lambda p=patch, b=box: check_landing(p.xyz_vehicle, scene.city, b, p.prior_xy, None, real),
        )
        medians.append(total)
        print(f"{len(patch.xyz_vehicle):9d} {total:8.3f}  {stages}   {r.match.accepted if r.match else None}")
    print(f"median over {PATCHES} patches: {np.median(medians):.3f} s (goal under 0.1 s)")
    first_checks(args.first_check_patches)


def first_check_child(seed: int, mode: str) -> None:
    """In a fresh process: the first check (after a rehearsal with ``mode`` "rehearsed"),
    then five more; one JSON line."""
    import json

    scene = AirborneScene.load("bgt")
    patch = draw_patch(scene, np.random.default_rng((seed, 7)))
    box = [patch.centre_xy + 1.5 * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])]
    rehearsal = rehearse(scene.city, patch.prior_xy) if mode == "rehearsed" else 0.0
    seconds = []
    for _ in range(1 + PATCH_REPEATS):
        t = time.perf_counter()
        check_landing(patch.xyz_vehicle, scene.city, box, patch.prior_xy)
        seconds.append(time.perf_counter() - t)
    print(json.dumps({"first": seconds[0], "warm": float(np.median(seconds[1:])), "rehearsal": rehearsal}))


def first_checks(patches: int) -> None:
    import json
    import subprocess

    print("\nthe first check in a process (fresh processes, the default parameters):")
    print(f"{'patch':>5} {'mode':>9} {'first s':>8} {'warm s':>7} {'first/warm':>10} {'rehearsal s':>11}")
    ratios = {"cold": [], "rehearsed": []}
    for seed in range(patches):
        for mode in ("cold", "rehearsed"):  # interleaved, patch by patch
            done = subprocess.run(
                [sys.executable, __file__, "--first-check-child", str(seed), mode],
                capture_output=True, text=True, check=True,
            )  # fmt: skip
            r = json.loads(done.stdout.strip().splitlines()[-1])
            ratios[mode].append(r["first"] / r["warm"])
            print(
                f"{seed:5d} {mode:>9} {r['first']:8.3f} {r['warm']:7.3f} {ratios[mode][-1]:10.2f} "
                f"{r['rehearsal']:11.3f}"
            )
    for mode, values in ratios.items():
        print(f"{mode}: first check {np.median(values):.2f}x the warm median (goal at most 1.2x)")


if __name__ == "__main__":
    main()
