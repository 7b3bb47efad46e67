"""Perch-planner speed on the Singapore CBD extract beside the thesis (sec. 3.5, tables 3.2/3.3).

Run: .venv/bin/python benchmarks/perch.py [--repeats N]

The thesis ran Java on a 3.2 GHz workstation on ~1000 buildings (787 x 665 m); this is
1801 solids (1222 buildings + 579 parts, ~2.1 x 2.2 km) on this machine. Times are the
planner only (map loading and spatial indexes excluded, as in the thesis), median of
``--repeats`` runs; the stage breakdown is of the median run.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.defaults import DEFAULT_MAP, DEFAULT_POI_LAT_LON_ALT
from planning.city import load_city
from planning.perch import Foi, PerchParams, Poi, plan_perch

THESIS_POI_MS = 116
THESIS_H_FOI_MS = {1.0: 871, 0.5: 1129, 0.2: 1999, 0.1: 3334, 0.01: 20533}
THESIS_V_FOI_MS = {1.0: 521, 0.5: 616, 0.2: 781, 0.1: 1109, 0.01: 3506}
# a 5 m x 5 m square on the Raffles Place green, and a 10 m x 5 m facade facing a street
H_FOI = ((-306.0, -266.0, 0.0), (-301.0, -266.0, 0.0), (-301.0, -261.0, 0.0), (-306.0, -261.0, 0.0))
V_FOI = ((-616.81, -265.3, 0.0), (-625.3, -270.59, 0.0), (-625.3, -270.59, 5.0), (-616.81, -265.3, 5.0))


def timed(city, target, params, repeats):
    runs = []
    for _ in range(repeats):
        t = time.perf_counter()
        plan = plan_perch(city, target, params)
        runs.append((time.perf_counter() - t, plan))
    runs.sort(key=lambda r: r[0])
    return runs[len(runs) // 2]


def stages(plan) -> str:
    return ", ".join(f"{k} {v * 1000:.1f}" for k, v in plan.timing_s.items() if k != "total")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    city = load_city(DEFAULT_MAP)
    city.build_indexes(faces=True)
    lat, lon, alt = DEFAULT_POI_LAT_LON_ALT
    poi = Poi(tuple(float(v) for v in city.frame.to_local(lat, lon, alt)))
    plan_perch(city, poi)  # warm-up
    print(f"map: {DEFAULT_MAP.name}, {len(city)} solids; median of {args.repeats} runs\n")
    print(
        f"{'case':<8} {'d_e m':>6} {'ours ms':>9} {'thesis ms':>10} {'goal ms':>8} {'points':>7} "
        f"{'feasible':>8}  stages (ms)"
    )
    dt, plan = timed(city, poi, PerchParams(), args.repeats)
    print(
        f"{'POI':<8} {'-':>6} {dt * 1000:9.2f} {THESIS_POI_MS:10d} {'< 20':>8} {'-':>7} "
        f"{plan.counts['feasible_edges']:8d}  {stages(plan)}"
    )
    for name, corners, thesis in (("h-FOI", H_FOI, THESIS_H_FOI_MS), ("v-FOI", V_FOI, THESIS_V_FOI_MS)):
        foi = Foi(corners)
        # corners rounded to the centimetre may sit just inside the wall: stand 2 cm off it
        foi = Foi(tuple(tuple(c + 0.02 * foi.normal) for c in foi.points_m))
        for step, thesis_ms in thesis.items():
            dt, plan = timed(city, foi, PerchParams(edge_step_m=step), args.repeats)
            goal = "< 200" if step == 0.1 else ""
            print(
                f"{name:<8} {step:6g} {dt * 1000:9.2f} {thesis_ms:10d} {goal:>8} "
                f"{plan.counts['candidate_points']:7d} {plan.counts['feasible_points']:8d}  {stages(plan)}"
            )


if __name__ == "__main__":
    main()
