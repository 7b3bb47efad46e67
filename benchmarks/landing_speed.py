"""Landing-check speed per stage beside the thesis's table 4.2.

Run: .venv/bin/python benchmarks/landing_speed.py

Simulated scans of a synthetic block (the tilting 2D LiDAR of gcs.sim.lidar at the
angular step that gives each size), checked end to end by perception.check_landing.
Thesis (table 4.2, C++ on a 2013 laptop): 8,725 points in 0.74 s and 33,609 in 0.99 s,
0.70-0.74 s of it in matching. Goals: 33.6k under 0.1 s, 1M under 2 s. Each size is run
once to warm up, then 7 times; the medians are printed.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.sim.lidar import Drift, LidarParams, simulate_scan
from perception.params import FilterParams
from perception.pipeline import LandingCheckParams, check_landing
from tests.perception.test_matching import CITY

THESIS = {8725: 0.74, 33609: 0.99}
REPEATS = 7  # the median of these runs is printed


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


def main() -> None:
    params = LandingCheckParams(filters=FilterParams(altitude_min_m=5, altitude_max_m=20))
    zone = [np.array([[-0.5, -0.5], [1.5, -0.5], [1.5, 1.5], [-0.5, 1.5]])]
    print(f"{'points':>9} {'total s':>8} {'thesis s':>9}  stages (ms)   accepted")
    for n in (8725, 33609, 300_000, 1_000_000):
        xyz, sensor = scan_of_size(n)
        check_landing(xyz, CITY, zone, (4.0, 2.0), sensor, params)  # warm-up
        totals, timings = [], []
        for _ in range(REPEATS):
            t = time.perf_counter()
            r = check_landing(xyz, CITY, zone, (4.0, 2.0), sensor, params)
            totals.append(time.perf_counter() - t)
            timings.append(r.timing_s)
        total = float(np.median(totals))
        stages = ", ".join(
            f"{k} {np.median([t[k] for t in timings]) * 1000:.0f}" for k in r.timing_s if k != "total"
        )
        thesis = f"{THESIS[n]:.2f}" if n in THESIS else "-"
        print(f"{len(xyz):9d} {total:8.3f} {thesis:>9}  {stages}   {r.match.accepted if r.match else None}")


if __name__ == "__main__":
    main()
