"""Perch and stare on ArduCopter 4.0.7 SITL beside the built-in simulator, in one run.

Run: .venv/bin/python benchmarks/perch_sitl.py [--runs N]

Each run flies ``data/procedures/parliament_house.toml`` end to end, approved in advance:
on the simulator (in-process, GPS-denied, drift drawn from seed N) and on a fresh
ArduCopter SITL with the LiDAR payload riding along (``gcs.payload.rig``; the EKF's frame
turned by a compass declination set off by 3-6 degrees and shifted 5 m by a drifting
GPS, both varied by run). The landing is judged by each one's truth: the simulator's
position at touchdown; SITL's position where it came down through the roof's height
(its world is flat). Printed: outcome, perch, landed error, drift, wall seconds, and the
median seconds per state of each.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.cmd.demo import PROCEDURE
from gcs.cmd.demo_copters import simulated_copter, sitl_copter
from gcs.payload.rig import RigConfig
from gcs.sitl import missing_reason
from missions.procedures.procedure_file import load_procedure
from missions.procedures.state import Outcome
from planning.city.load import load_city


def fly(copter, city, spec, out: Path) -> dict:
    started = time.perf_counter()
    with copter as c:
        proc = spec.build(c.vehicle, city, out, lambda _r: True)
        r = proc.run()
        judged = c.judge(r.zone_centre_map_m) if r.outcome == Outcome.PERCHING else {}
        return {
            "outcome": r.outcome,
            "reason": r.reason,
            "perch": r.perch_rank,
            "error_m": judged.get("landed_error_m"),
            "touchdown_m": judged.get("touchdown_error_m"),
            "drift": c.drift(),
            "seconds": time.perf_counter() - started,
            "state_s": dict(r.state_s),
        }


def rig_config(run: int) -> RigConfig:
    angle = math.radians(72.0 * run)
    heading = (3.0 + run % 4) * (1 if run % 2 == 0 else -1)
    return RigConfig(
        drift_offset_m=(5.0 * math.cos(angle), 5.0 * math.sin(angle)), heading_error_deg=heading, seed=run
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    spec = load_procedure(PROCEDURE)
    city = load_city(spec.map_path)
    home = spec.home_map_m(city)
    results: dict[str, list[dict]] = {"simulator": [], "ArduCopter SITL": []}
    with tempfile.TemporaryDirectory() as tmp:
        for run in range(args.runs):
            simulated = simulated_copter(city, home, seed=run + 1)
            results["simulator"].append(fly(simulated, city, spec, Path(tmp)))
            if missing_reason("copter") is None:
                copter = sitl_copter(PROCEDURE, home, rig_config(run))
                results["ArduCopter SITL"].append(fly(copter, city, spec, Path(tmp)))
    if missing_reason("copter") is not None:
        print(f"SITL: {missing_reason('copter')}")
    print("| flown by | run | outcome | perch | landed error (m) | drift (m, deg) | wall s |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for who, runs in results.items():
        for i, r in enumerate(runs):
            err = f"{r['error_m']:.2f}" if r["error_m"] is not None else "-"
            if r["touchdown_m"] is not None:
                err += f" (touchdown {r['touchdown_m']:.2f})"
            d = r["drift"]
            drift = f"{d['offset_m']:.1f}, {d['yaw_deg']:.1f}" if d.get("offset_m") is not None else "-"
            cells = [who, i + 1, r["outcome"], r["perch"], err, drift, f"{r['seconds']:.1f}"]
            print("| " + " | ".join(map(str, cells)) + " |")
    states = [s for s in results["ArduCopter SITL"][0]["state_s"]] if results["ArduCopter SITL"] else []
    states = list(dict.fromkeys(states + [s for r in results["simulator"] for s in r["state_s"]]))
    print()
    print("| state (median wall s) | simulator (speedup 20) | ArduCopter SITL (speedup 5) |")
    print("| --- | --- | --- |")
    for state in states:
        cells = []
        for runs in results.values():
            values = [r["state_s"][state] for r in runs if state in r["state_s"]]
            cells.append(f"{statistics.median(values):.1f}" if values else "-")
        print(f"| {state} | {cells[0]} | {cells[1]} |")
    for who, runs in results.items():
        for i, r in enumerate(runs):
            if r["outcome"] != "perching":
                print(f"{who} run {i + 1}: {r['outcome']}: {r['reason']}")
        errors = [r["error_m"] for r in runs if r["error_m"] is not None]
        if errors:
            median = statistics.median(errors)
            perched = f"{len(errors)}/{len(runs)} perched"
            print(f"{who}: {perched}, landed error median {median:.2f} m, max {max(errors):.2f} m")


if __name__ == "__main__":
    main()
