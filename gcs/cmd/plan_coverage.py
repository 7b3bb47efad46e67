"""``vantage plan coverage``: continuous-coverage loops for fixed-wing UAVs (thesis ch. 2).

The city is a scenario file (the thesis's synthetic cities, ``data/scenarios/``) or a map
with an area polygon in WGS84. Hazards are local metres. Parameters come from a TOML file
with [camera], [pso], [uav], [ga] and [coverage] tables.
"""

from __future__ import annotations

import argparse
import sys
from contextlib import nullcontext
from dataclasses import replace

import numpy as np
import shapely

from gcs.cmd.args import floats, integer_within, number_within, points
from gcs.cmd.map_args import add_map_crs_options, load_map
from gcs.cmd.output import print_json, stdout_to_stderr
from gcs.cmd.progress import ProgressPrinter
from gcs.conventions import Autopilot
from gcs.json_text import dumps
from missions.airframe import Airframe
from planning.atomic_file import check_writable, writable_folder, write_text_atomic
from planning.city.model import Hazard
from planning.coverage.params import CameraParams, CoverageParams, GaParams, PsoParams, Selector, UavParams
from planning.coverage.planner import plan_coverage
from planning.coverage.scenario import load_scenario
from planning.coverage.stage import Stage
from planning.errors import ExitCode, InputError
from planning.params import params_from_mapping, read_toml

TABLES = {"camera": CameraParams, "pso": PsoParams, "uav": UavParams, "ga": GaParams}


def coverage_params(path, selector: str | None) -> CoverageParams:
    """Defaults, overridden by the [camera] [pso] [uav] [ga] and [coverage] tables of one
    TOML file (read once); an unknown table or key is named."""
    values: dict = {}
    if path:
        data = read_toml(path, "parameter file")
        unknown = sorted(set(data) - set(TABLES) - {"coverage"})
        if unknown:
            raise InputError(
                f"{path}: unknown table [{unknown[0]}]; expected {', '.join([*TABLES, 'coverage'])}"
            )
        top = data.get("coverage", {})
        nested = sorted(set(top) & set(TABLES))
        if nested:
            raise InputError(f"{path}: [{nested[0]}] is a table of its own, not a key of [coverage]")
        values = dict(top)
        for name, cls in TABLES.items():
            values[name] = params_from_mapping(cls, data.get(name, {}), f"{path} [{name}]")
    if selector:
        values["selector"] = selector
    return params_from_mapping(CoverageParams, values, f"{path} [coverage]" if path else "parameters")


def run(args: argparse.Namespace) -> int:
    if args.uavs is not None and args.revisit_s is not None:
        raise InputError(
            "give --uavs N (it says the revisit) or --revisit-s T (it sizes the fleet), not both"
        )
    uavs = args.uavs or 1
    city, area, interval = _inputs(args)
    params = coverage_params(args.params, args.selector)
    city.build_indexes()
    bar = ProgressPrinter(enabled=not args.json)

    def progress(stage: Stage, done: int, total: int) -> None:
        bar(stage.label, done, total)

    if args.workers or args.ray_address:
        from planning.coverage.ray_tiles import TILE_M, RayTiles

        # with --json, whatever Ray prints on stdout (a dead worker's report) goes to stderr
        quiet = stdout_to_stderr() if args.json else nullcontext()
        budget = int(args.sky_budget_gb * 1e9) if args.sky_budget_gb else None
        tiles = RayTiles(args.workers, args.ray_address, args.tile_m or TILE_M, sky_budget_bytes=budget)
        with quiet, tiles as engine:
            plan = plan_coverage(city, area, interval, uavs, params, progress, engine, args.revisit_s)
    else:
        plan = plan_coverage(city, area, interval, uavs, params, progress, revisit_s=args.revisit_s)
    out = plan.as_dict()
    hazards = [h.position_m for h in city.hazards]
    if args.missions:
        out.update(_write_missions(args, plan, city, area, hazards, params))
    if args.output:
        write_text_atomic(args.output, dumps(out) + "\n")
    if args.png:
        from planning.coverage.picture import draw_coverage_plan

        draw_coverage_plan(city, plan, args.png, hazards)
    if args.json:
        print_json(out)
    else:
        _print_plan(plan, hazards, args)
    return ExitCode.OK if plan.feasible else ExitCode.NOT_FEASIBLE


def _inputs(args: argparse.Namespace):
    """(city, area polygon in the map frame, sampling interval m), every option checked
    before any planning: a bad one is refused in a line, not after minutes of work."""
    for flag, value in (("--tile-m", args.tile_m), ("--sky-budget-gb", args.sky_budget_gb)):
        if value and not (args.workers or args.ray_address):
            raise InputError(
                f"{flag} is for a plan in tiles on Ray: give --workers N or --ray-address ADDR too"
            )
    for path in (args.output, args.png):
        if path:
            check_writable(path)
    if args.missions:
        writable_folder(args.missions)
    if args.scenario and (args.map or args.area):
        raise InputError(
            "give --scenario FILE, or --map FILE with --area; not both (a scenario holds its own city)"
        )
    if args.scenario:
        sc = load_scenario(args.scenario)
        city, area, interval = sc.city, sc.area, sc.interval_m
    else:
        if not args.map or not args.area:
            raise InputError('give --scenario FILE, or --map FILE with --area "LAT,LON;LAT,LON;..."')
        city = load_map(args.map, args)
        corners = points(args.area, None, 2, "--area")
        area = shapely.Polygon(np.array([city.frame.to_local(lat, lon)[:2] for lat, lon in corners]))
        if not area.is_valid or area.area <= 0:
            raise InputError("--area must be a simple polygon of at least 3 corners")
        if len(city) and not area.intersects(extent := shapely.box(*city.bounds_m)):
            raise InputError(
                f"--area lies {area.distance(extent) / 1000:.1f} km from the map's buildings "
                f"({args.map}): it would plan empty ground"
            )
        interval = args.interval_m
    if args.hazard:
        city = replace(city, hazards=tuple(Hazard(tuple(floats(h, 3, "--hazard"))) for h in args.hazard))
    return city, area, interval


def _write_missions(args, plan, city, area, hazards, params) -> dict:
    """One mission file per UAV (and, beside a .waypoints file, its fence), said aloud."""
    from missions.builders import coverage_missions
    from missions.formats.files import write_mission_file

    folder = writable_folder(args.missions)
    written = []
    turn_m, keep_out_m = params.uav.turn_radius_min_m, params.hazard_keep_out_m
    built = coverage_missions(plan, city.frame, area, hazards, turn_m, args.gimbal, keep_out_m=keep_out_m,
                              camera=args.camera)  # fmt: skip
    for note in built.fence_notes:
        print(f"note: fence: {note}", file=sys.stderr)
    for i, m in enumerate(built.per_uav):
        path = folder / f"uav{i + 1}.{args.mission_format}"
        written.append(str(write_mission_file(path, m, Autopilot.PX4, Airframe.PLANE)))
        if args.mission_format == "waypoints" and len(m["fence"]):
            # a .waypoints file holds a flight plan only: the fence goes beside it, said aloud
            fence_file = write_mission_file(folder / f"uav{i + 1}_fence.plan", {"fence": m["fence"]})
            written.append(str(fence_file))
            print(f"note: .waypoints holds no geofence; its {len(m['fence'])} items are in {fence_file}",
                  file=sys.stderr)  # fmt: skip
    return {"fence_notes": built.fence_notes, "missions": written}


def _print_plan(plan, hazards, args) -> None:
    print(
        f"coverage {plan.coverage_fraction:.2%} of {int(plan.reachable.sum())} reachable surface points "
        f"({plan.unreachable_points} unreachable), {len(plan.uavs)} UAV(s)"
    )
    for i, u in enumerate(plan.uavs):
        check = u.loop.check
        state = "within limits" if check.ok else "LIMITS NOT MET: " + "; ".join(check.violations)
        period = u.length_m / plan.airspeed_m_s
        loop = f"loop {u.length_m:.0f} m ({period:.0f} s)"
        print(f"  UAV {i + 1}: {len(u.vantage_points)} photos, {loop}, {state}")
    goal = f" (asked: {plan.revisit_goal_s:g} s)" if plan.revisit_goal_s else ""
    print(f"  revisit {plan.revisit_s:.0f} s: the longest loop at {plan.airspeed_m_s:g} m/s{goal}")
    if len(hazards):
        print(
            f"  hazard exposure {plan.exposure['exposure']:.3f}, "
            f"closest approach 1/d {plan.exposure['min_distance']:.3f}"
        )
    for k, v in plan.notes.items():
        print(f"  {k}: {v}")
    print("  stages (s): " + ", ".join(f"{k} {v:.2f}" for k, v in plan.timing_s.items()))
    for label, p in (("plan", args.output), ("picture", args.png)):
        if p:
            print(f"  {label}: {p}")


def add_parser(sub) -> None:
    p = sub.add_parser("coverage", help="continuous-coverage loops for fixed-wing UAVs")
    p.add_argument("--scenario", help="TOML scenario (data/scenarios/)")
    p.add_argument("--map", help="map file, with --area")
    add_map_crs_options(p)
    p.add_argument("--area", metavar="LAT,LON;LAT,LON;...", help="the area to cover, WGS84")
    p.add_argument(
        "--interval-m",
        type=number_within(0.1, 100.0, "m"),
        default=2.0,
        help="surface sampling with --map (default 2 m)",
    )
    p.add_argument(
        "--uavs",
        type=integer_within(1, 20, "a number of UAVs"),
        help="fly N UAVs (default 1); says the revisit",
    )
    p.add_argument(
        "--revisit-s",
        type=number_within(1.0, 1e6, "s"),
        help="size the fleet: the fewest UAVs whose every loop is flown within T seconds",
    )
    p.add_argument("--hazard", action="append", metavar="X,Y,Z", help="a hazard in local metres (repeat)")
    p.add_argument("--params", help="TOML with [camera] [pso] [uav] [ga] [coverage] tables")
    p.add_argument(
        "--selector", choices=[s.value for s in Selector], help="vantage-set selection (default setcover)"
    )
    p.add_argument("--missions", metavar="DIR", help="write one mission (+ fence) per UAV here")
    p.add_argument("--mission-format", choices=["plan", "waypoints"], default="plan")
    p.add_argument(
        "--gimbal",
        choices=["v2", "v1", "roi"],
        default="v2",
        help="v1: DO_MOUNT_CONTROL (ArduPilot <4.3); roi: DO_SET_ROI at each photo's target (ArduPlane 4.0)",
    )
    p.add_argument(
        "--camera", choices=["v2", "v1"], default="v2", help="v1: DO_DIGICAM_CONTROL (ArduPilot before 4.4)"
    )
    p.add_argument(
        "--workers",
        type=integer_within(1, 1024, "a number of workers"),
        help="plan in tiles on a local Ray runtime of N workers (needs vantage[cluster])",
    )
    p.add_argument("--ray-address", metavar="ADDR", help="plan in tiles on the Ray cluster at ADDR")
    p.add_argument(
        "--tile-m",
        type=number_within(1.0, 100000.0, "m"),
        help="tile side with --workers or --ray-address (default 100 m)",
    )
    p.add_argument(
        "--sky-budget-gb",
        type=number_within(0.001, 100000.0, "GB"),
        help="skies the object store holds at once, cast and freed in bands of tiles (default: half of it)",
    )
    p.add_argument("--json", action="store_true")
    p.add_argument("--png", help="write a picture of the plan")
    p.add_argument("-o", "--output", help="write the plan as JSON")
    p.set_defaults(func=run)
