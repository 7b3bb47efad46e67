"""``vantage demo``: the main job on the bundled defaults, with nothing but this checkout.

1. Perch and stare by Parliament House (``data/procedures/parliament_house.toml``): a
   simulated GPS-denied copter with a LiDAR, whose own frame drifts from the map by
   metres and degrees, is started in-process on a lossy memory link; the procedure
   plans the perch, flies over it, scans, localizes the zone by matching roof contours
   to the map, approves (``--yes`` is implied), descends in the vehicle's frame and
   lands. The landed error is measured against the zone centre with the simulator's
   truth, which the GCS never sees.
2. A two-UAV coverage plan of a district (Raffles Place), uploaded (mission and fence,
   verified) to two simulated planes.

Prints a summary (``--json``: one object) and writes pictures and JSON to ``--out``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import shapely

from gcs.cmd.output import dumps, print_json
from gcs.defaults import DATA_DIR
from planning.atomic_file import writable_folder, write_text_atomic
from planning.errors import ExitCode

PROCEDURE = DATA_DIR / "procedures" / "parliament_house.toml"
# the district the planes cover: about 110 x 110 m around Raffles Place (lat, lon corners)
DISTRICT = ((1.2836, 103.8510), (1.2836, 103.8520), (1.2846, 103.8520), (1.2846, 103.8510))
DEMO_DRIFT_SEED = 1


def perch_and_stare(city, spec, out: Path, quiet: bool) -> dict:
    from gcs.cmd.run import print_transition, write_outputs
    from gcs.mock_links import FaultModel
    from gcs.sim.config import SimConfig
    from gcs.sim.estimate import DriftParams
    from gcs.sim.in_process import start_simulated
    from missions.procedures.perch_and_stare import PerchAndStare

    target = spec.target(city)
    home = spec.home_map_m(city)
    config = SimConfig(
        speedup=20.0,
        gps_denied=True,
        drift=DriftParams(6.0, 8.0, seed=DEMO_DRIFT_SEED),
        home_map_m=(float(home[0]), float(home[1])),
    )
    started = time.perf_counter()
    with start_simulated(city, config, FaultModel(drop=0.02, delay_s=0.002, seed=DEMO_DRIFT_SEED)) as s:
        drift = s.sim.estimate.drift
        proc = PerchAndStare(
            s.vehicle,
            city,
            target,
            home,
            out / "scans",
            lambda _request: True,
            perch_params=spec.perch,
            check_params=spec.check,
            params=spec.procedure,
            on_transition=None if quiet else print_transition,
        )
        result = proc.run()
        truth = s.sim.true_position_m
    files = write_outputs(out, proc, result, city)
    offset = np.array([drift.x_m, drift.y_m]) - home[:2]
    summary = {
        "outcome": result.outcome,
        "reason": result.reason,
        "perch": result.perch,
        "perch_rank": result.perch_rank,
        "match": result.match,
        "zone": result.zone,
        "drift": {"offset_m": round(float(np.hypot(*offset)), 2), "yaw_deg": round(drift.yaw_deg, 2)},
        "log": [t.as_dict() for t in result.log],
        "state_s": {k: round(v, 2) for k, v in result.state_s.items()},
        "seconds": round(time.perf_counter() - started, 1),
        "files": files,
    }
    if result.outcome == "perching" and result.zone_centre_map_m is not None:
        centre = np.asarray(result.zone_centre_map_m)
        summary["zone_centre_map_m"] = result.zone_centre_map_m
        summary["landed_true_map_m"] = np.round(truth, 3).tolist()
        summary["landed_error_m"] = round(float(np.hypot(*(truth[:2] - centre[:2]))), 3)
        summary["landed_on_roof"] = bool(abs(truth[2] - centre[2]) < 0.1)
    if result.landed_map_m is not None:
        summary["landed_map_m"] = result.landed_map_m
    return summary


def coverage(city, out: Path, quiet: bool) -> dict:
    from gcs.mock_links import FaultModel
    from gcs.sim.config import SimConfig
    from gcs.sim.in_process import start_simulated
    from missions.builders import coverage_missions
    from planning.coverage.params import CoverageParams
    from planning.coverage.picture import draw_coverage_plan
    from planning.coverage.planner import plan_coverage

    started = time.perf_counter()
    area = shapely.Polygon([city.frame.to_local(lat, lon)[:2] for lat, lon in DISTRICT])
    params = CoverageParams()
    plan = plan_coverage(city, area, 4.0, 2, params)
    planned_s = time.perf_counter() - started
    missions = coverage_missions(plan, city.frame, area, [], params.uav.turn_radius_min_m).per_uav
    uploads = []
    for i, m in enumerate(missions):
        config = SimConfig(vehicle="plane", autopilot="px4" if i else "ardupilot")
        with start_simulated(city, config, FaultModel(drop=0.05, seed=i), system_id=2 + i) as s:
            for kind in ("mission", "fence"):
                r = s.vehicle.upload(m[kind])
                uploads.append(
                    {
                        "uav": i + 1,
                        "system_id": 2 + i,
                        "autopilot": config.autopilot,
                        "type": kind,
                        "items": r.items,
                        "verified": r.verified,
                        "seconds": round(r.seconds, 2),
                        "retries": r.retries,
                    }
                )
        if not quiet:
            print(
                f"  uploaded UAV {i + 1}'s mission and fence to simulated plane {2 + i} ({config.autopilot})"
            )
    draw_coverage_plan(city, plan, out / "coverage.png", [])
    write_text_atomic(out / "coverage.json", dumps(plan.as_dict()) + "\n")
    return {
        "coverage_fraction": round(plan.coverage_fraction, 4),
        "reachable_points": int(plan.reachable.sum()),
        "uavs": [
            {
                "photos": len(u.vantage_points),
                "loop_m": round(u.length_m, 1),
                "within_limits": u.loop.check.ok,
            }
            for u in plan.uavs
        ],
        "uploads": uploads,
        "plan_s": round(planned_s, 2),
        "timing_s": {k: round(v, 2) for k, v in plan.timing_s.items()},
        "files": {"coverage_png": str(out / "coverage.png"), "coverage_json": str(out / "coverage.json")},
    }


def run(args: argparse.Namespace) -> int:
    from missions.procedures.procedure_file import load_procedure
    from planning.city.load import load_city
    from planning.perch.picture import draw_perch_plan
    from planning.perch.planner import plan_perch

    out = writable_folder(args.out)
    spec = load_procedure(PROCEDURE)
    city = load_city(spec.map_path)
    quiet = args.json
    if not quiet:
        print(f"perch and stare on {spec.map_path.name} ({len(city)} buildings), GPS-denied copter:")
    perch = perch_and_stare(city, spec, out, quiet)
    target = spec.target(city)
    draw_perch_plan(city, target, plan_perch(city, target, spec.perch), out / "perch.png")
    perch["files"]["perch_png"] = str(out / "perch.png")
    if not quiet:
        print("coverage of the district around it, two planes:")
    cover = coverage(city, out, quiet)
    summary = {"perch_and_stare": perch, "coverage": cover}
    # the flat keys the issue names, for scripts
    summary.update(
        landed_error_m=perch.get("landed_error_m"),
        perch=perch["perch"],
        match=perch["match"],
        zone=perch["zone"],
    )
    write_text_atomic(out / "demo.json", dumps(summary) + "\n")
    if args.json:
        print_json(summary)
    else:
        print_summary(perch, cover, out)
    return ExitCode.OK if perch["outcome"] == "perching" else ExitCode.NOT_FEASIBLE


def print_summary(perch: dict, cover: dict, out: Path) -> None:
    print()
    print(f"PERCH AND STARE: {perch['outcome'].upper()} - {perch['reason']} ({perch['seconds']} s)")
    p = perch["perch"]
    if p:
        print(f"  perch #{perch['perch_rank']}: {p['lat']:.6f}, {p['lon']:.6f}, roof {p['building_id']}, "
              f"{p['distance_m']:.1f} m from the target")  # fmt: skip
    m, z = perch["match"], perch["zone"]
    if m:
        print(f"  match: r_pa {m['r_pa']:.0%}, r_fspd {m['r_fspd']:.0%}, yaw {m['yaw_deg']:.2f} deg, "
              f"{'accepted' if m['accepted'] else 'rejected'}")  # fmt: skip
    if z:
        print(f"  zone: inclination {z['inclination_deg']:.1f} deg, roughness {z['roughness_mm']:.0f} mm, "
              f"{'feasible' if z['feasible'] else 'not feasible'} ({z['reason']})")  # fmt: skip
    d = perch["drift"]
    if "landed_error_m" in perch:
        where = "on the roof" if perch["landed_on_roof"] else "NOT on the roof"
        print(f"  landed {perch['landed_error_m']:.2f} m from the zone centre (simulator truth), {where}; "
              f"its own frame had drifted {d['offset_m']:.1f} m and {d['yaw_deg']:.1f} deg")  # fmt: skip
    print("  stages (s): " + ", ".join(f"{k} {v:.1f}" for k, v in perch["state_s"].items()))
    print(
        f"COVERAGE: {cover['coverage_fraction']:.1%} of {cover['reachable_points']} reachable surface points"
    )
    for i, u in enumerate(cover["uavs"], 1):
        print(f"  UAV {i}: {u['photos']} photos, loop {u['loop_m']:.0f} m, "
              f"{'within limits' if u['within_limits'] else 'LIMITS NOT MET'}")  # fmt: skip
    for up in cover["uploads"]:
        ok = "verified" if up["verified"] else "NOT verified"
        print(f"  upload UAV {up['uav']} {up['type']}: {up['items']} items to plane {up['system_id']} "
              f"({up['autopilot']}), {ok}, {up['seconds']} s")  # fmt: skip
    print("  stages (s): " + ", ".join(f"{k} {v:.1f}" for k, v in cover["timing_s"].items()))
    print(f"files in {out}/: demo.json, procedure.json, perch.png, landing.png, coverage.png, coverage.json")


def add_parser(sub) -> None:
    p = sub.add_parser("demo", help="run the main job on the bundled defaults (simulated vehicles)")
    p.add_argument("--out", default="out", help="directory for pictures and JSON (default: out)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)
