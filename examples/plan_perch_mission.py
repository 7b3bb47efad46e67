"""Plan perch spots that see a point of interest, and write the copter's mission to the
best one as QGroundControl and Mission Planner files.

    python examples/plan_perch_mission.py [--poi LAT,LON,ALT] [--out DIR]

The map and the procedure are the bundled ones (Singapore CBD, Parliament House); the
mission is the one perch-and-stare would upload: take off at home, climb over the
buildings in a corridor, and hover at the scan height over perch 1.
"""

import argparse
from pathlib import Path

from gcs.defaults import DATA_DIR
from missions.airframe import Airframe
from missions.autopilot import Autopilot
from missions.formats.files import write_mission_file
from missions.procedures.perch_mission import perch_leg
from missions.procedures.procedure_file import load_procedure
from planning.city.load import load_city
from planning.perch import Poi, plan_perch


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poi", help="the point of interest, LAT,LON,ALT (default: the procedure's target)")
    ap.add_argument("--out", default="out/perch_mission", help="where the mission files go")
    args = ap.parse_args()
    spec = load_procedure(DATA_DIR / "procedures" / "parliament_house.toml")
    city = load_city(spec.map_path)
    if args.poi:
        lat, lon, alt = (float(v) for v in args.poi.split(","))
        target = Poi(tuple(city.frame.to_local(lat, lon, alt)))
    else:
        target = spec.target(city)
    plan = plan_perch(city, target, spec.perch)
    for rank, p in enumerate(plan.perches[:3], 1):
        print(f"#{rank} roof {p.building_id}, {p.distance_m:.1f} m from the target")
    best, proc = plan.perches[0], spec.procedure
    roof = float(city.top_m[best.building_index])
    leg = perch_leg(city, spec.home_map_m(city), best.position_m, roof, proc.scan_height_m,
                    proc.corridor_m, proc.transit_margin_m, proc.max_altitude_m)  # fmt: skip
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for ext in ("plan", "waypoints"):
        files = {"mission": leg.mission}
        path = write_mission_file(out / f"perch.{ext}", files, Autopilot.ARDUPILOT, Airframe.COPTER)
        print(f"wrote {path}: {len(leg.mission.items)} items")


if __name__ == "__main__":
    main()
