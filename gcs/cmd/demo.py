"""``vantage demo``: the main job on the bundled defaults, with nothing but this checkout.

1. Perch and stare by Parliament House (``data/procedures/parliament_house.toml``): a
   simulated GPS-denied copter with a LiDAR, whose own frame drifts from the map by
   metres and degrees, is started in-process on a lossy memory link (``--sitl``: a
   real ArduCopter SITL with the LiDAR payload riding along, ``gcs.cmd.demo_copters``); the procedure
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

import shapely

from gcs.cmd.output import print_json
from gcs.defaults import DATA_DIR
from gcs.json_text import dumps
from planning.atomic_file import writable_folder, write_text_atomic
from planning.errors import ExitCode

PROCEDURE = DATA_DIR / "procedures" / "parliament_house.toml"
# the district the planes cover: about 110 x 110 m around Raffles Place (lat, lon corners)
DISTRICT = ((1.2836, 103.8510), (1.2836, 103.8520), (1.2846, 103.8520), (1.2846, 103.8510))


def perch_and_stare(city, spec, out: Path, quiet: bool, sitl: bool = False) -> dict:
    from gcs.cmd.demo_copters import simulated_copter, sitl_copter
    from gcs.cmd.run import print_transition
    from gcs.procedure_record import write_procedure_record
    from missions.procedures.state import Outcome

    target = spec.target(city)
    home = spec.home_map_m(city)
    started = time.perf_counter()
    copter = sitl_copter(PROCEDURE, home) if sitl else simulated_copter(city, home)
    with copter as c:
        if not quiet:
            print(f"  flown by {c.flown_by}")
        proc = spec.build(
            c.vehicle,
            city,
            out / "scans",
            lambda _request: True,
            target=target,
            home_map_m=home,
            on_transition=None if quiet else print_transition,
        )
        result = proc.run()
        judged = c.judge(result.zone_centre_map_m) if result.outcome == Outcome.PERCHING else {}
        drift = c.drift()
        flown_by = c.flown_by
    files = write_procedure_record(out, proc, result, city)
    summary = {
        "outcome": result.outcome,
        "reason": result.reason,
        "flown_by": flown_by,
        "perch": result.perch,
        "perch_rank": result.perch_rank,
        "match": result.match,
        "zone": result.zone,
        "drift": drift,
        "link_loss": result.link_loss,
        "log": [t.as_dict() for t in result.log],
        "state_s": {k: round(v, 2) for k, v in result.state_s.items()},
        "seconds": round(time.perf_counter() - started, 1),
        "files": files,
    }
    if judged:
        summary["zone_centre_map_m"] = result.zone_centre_map_m
        summary.update(judged)
    if result.landed_map_m is not None:
        summary["landed_map_m"] = result.landed_map_m
    return summary


def coverage(city, out: Path, quiet: bool) -> dict:
    from gcs.mock_links import FaultModel
    from gcs.sim.plane_fleet import upload_to_simulated_planes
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

    def uploaded(u: dict) -> None:
        if not quiet and u["type"] == "fence":
            print(
                f"  uploaded UAV {u['uav']}'s mission and fence to simulated plane {u['system_id']}"
                f" ({u['autopilot']})"
            )

    faults = lambda i: FaultModel(drop=0.05, seed=i)  # noqa: E731
    uploads = upload_to_simulated_planes(city, missions, faults, uploaded)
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
    if args.sitl:
        require_sitl()
    perch = perch_and_stare(city, spec, out, quiet, sitl=args.sitl)
    target = spec.target(city)
    draw_perch_plan(
        city,
        target,
        plan_perch(city, target, spec.perch),
        out / "perch.png",
        camera_range_m=spec.perch.camera_range_m,
    )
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


def require_sitl() -> None:
    from gcs.sitl import SitlError, missing_reason
    from missions.airframe import Airframe

    reason = missing_reason(Airframe.COPTER)
    if reason is not None:
        raise SitlError(f"--sitl: {reason}")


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
    drifted = (
        f"its own frame had drifted {d['offset_m']:.1f} m and {d['yaw_deg']:.1f} deg"
        if d.get("offset_m") is not None
        else "its drift was not measured"
    )
    if "touchdown_error_m" in perch and "landed_error_m" in perch:
        print(f"  came down through the roof's height {perch['landed_error_m']:.2f} m from the zone centre "
              f"(SITL truth; SITL's ground is flat: touched down {perch['touchdown_error_m']:.2f} m off it); "
              f"{drifted}")  # fmt: skip
    elif "landed_error_m" in perch:
        where = "on the roof" if perch["landed_on_roof"] else "NOT on the roof"
        print(f"  landed {perch['landed_error_m']:.2f} m from the zone centre (simulator truth), {where}; "
              f"{drifted}")  # fmt: skip
    print(f"  flown by {perch['flown_by']}; on link loss: {perch['link_loss']}")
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


def add_parser(sub, help: str) -> None:
    p = sub.add_parser("demo", help=help)
    p.add_argument(
        "--sitl",
        action="store_true",
        help="fly the perch and stare on ArduCopter SITL (../shared/sitl or $VANTAGE_SITL_DIR) "
        "with the LiDAR payload riding along, instead of the built-in simulator",
    )
    p.add_argument("--out", default="out", help="directory for pictures and JSON (default: out)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)
