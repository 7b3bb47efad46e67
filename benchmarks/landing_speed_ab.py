"""The landing check's speed on two (or more) source trees, measured in one run, interleaved.

Run: .venv/bin/python benchmarks/landing_speed_ab.py TREE TREE [...] [--reps 15]
     (a tree is a checkout, e.g. ``git worktree add /tmp/base REV``, with a .venv)

This machine's speed moves by a factor of two from hour to hour, so two runs of
``landing_speed.py`` an hour apart compare the hours, not the code. Here one worker
process per tree loads the same checks (the 9 real Delft patches of ``landing_speed.py``,
and its simulated 8,725 and 33,609 points), warms up, and then the checks are asked of
the workers in turn, rotating who goes first, so every tree meets the same moments of
the machine. Printed per tree: the median over the patches of each patch's median and of
each patch's fastest run (the least disturbed), and the same for the simulated scans.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

CHECKS = 11  # 9 patches, then the 2 simulated sizes


def worker(root: str) -> None:
    """Load the checks from the tree at ``root``, then time the one named on each stdin line.
    They are built here, from what every tree since the airborne patches has, rather than
    by a helper of ``landing_speed.py``, so that older trees can be measured too."""
    sys.path.insert(0, root)
    from benchmarks.airborne_patches import DELFT_OVERHANG_M, AirborneScene, draw_patch
    from benchmarks.landing_speed import scan_of_size
    from perception.params import ContourParams, FilterParams
    from perception.pipeline import LandingCheckParams, check_landing
    from tests.perception.test_matching import CITY

    real = LandingCheckParams(
        filters=FilterParams(altitude_min_m=2.0, altitude_max_m=20.0),
        contour=ContourParams(map_overhang_m=DELFT_OVERHANG_M),
    )
    sim = LandingCheckParams(filters=FilterParams(altitude_min_m=5, altitude_max_m=20))
    scene = AirborneScene.load("bgt")
    checks = []
    for seed in range(9):
        p = draw_patch(scene, np.random.default_rng((seed, 7)))
        box = [p.centre_xy + 1.5 * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])]
        checks.append(lambda p=p, b=box: check_landing(p.xyz_vehicle, scene.city, b, p.prior_xy, None, real))
    zone = [np.array([[-0.5, -0.5], [1.5, -0.5], [1.5, 1.5], [-0.5, 1.5]])]
    for n in (8725, 33609):
        xyz, sensor = scan_of_size(n)
        checks.append(lambda x=xyz, s=sensor: check_landing(x, CITY, zone, (4.0, 2.0), s, sim))
    for c in checks:
        c()
    print("ready", flush=True)
    for line in sys.stdin:
        start = time.perf_counter()
        checks[int(line)]()
        print(time.perf_counter() - start, flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("trees", nargs="+", help="source trees, each with its .venv")
    ap.add_argument("--reps", type=int, default=15, help="runs of every check on every tree")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        return worker(args.worker)
    me = str(Path(__file__).resolve())
    trees = [str(Path(t).resolve()) for t in args.trees]
    procs = [
        subprocess.Popen(
            [f"{t}/.venv/bin/python", me, "--worker", t, t],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        for t in trees
    ]
    try:
        for p in procs:
            if p.stdout.readline().strip() != "ready":
                raise SystemExit("a worker failed to load its checks")
        seconds = {t: [[] for _ in range(CHECKS)] for t in trees}
        for r in range(args.reps):
            order = list(zip(trees, procs, strict=True))
            order = order[r % len(order) :] + order[: r % len(order)]
            for k in range(CHECKS):
                for t, p in order:
                    p.stdin.write(f"{k}\n")
                    p.stdin.flush()
                    seconds[t][k].append(float(p.stdout.readline()))
    finally:
        for p in procs:
            p.stdin.close()
            p.wait()
    print(f"{args.reps} runs of each check on each tree, interleaved (ms):")
    print(f"{'tree':<40} {'real median':>12} {'real fastest':>13} {'8,725 median':>13} {'33,609 median':>14}")
    for t in trees:
        med = [float(np.median(s)) * 1000 for s in seconds[t]]
        low = [float(np.min(s)) * 1000 for s in seconds[t]]
        print(f"{t:<40} {np.median(med[:9]):12.1f} {np.median(low[:9]):13.1f} {med[9]:13.1f} {med[10]:14.1f}")


if __name__ == "__main__":
    main()
