"""Land-check a LiDAR cloud: localize the landing zone in a scan without GPS, by matching
the roofs' contours to the map, and vet its slope and roughness.

    python examples/land_check_cloud.py [--out landing.png]

The scan is cast by Vantage's LiDAR model over perch 1 of the bundled procedure, from a
vehicle whose own frame is 40 m and 4 degrees off the map (what odometry drifts to), so
only the match can say where the zone is. A real scan goes the same way: read it with
``perception.cloud.read_cloud`` (.ply, .pcd, .las, .laz, .npz, .xyz), or use
``vantage land-check``.
"""

import argparse
from dataclasses import replace

import numpy as np

from gcs.defaults import DATA_DIR
from gcs.sim.lidar import Drift, LidarParams, simulate_scan
from missions.procedures.landing_zone import zone_for_perch
from missions.procedures.procedure_file import load_procedure
from perception.picture import draw_landing_report
from perception.pipeline import check_landing
from planning.city.load import load_city
from planning.perch.planner import plan_perch


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="landing.png", help="the picture of the check")
    args = ap.parse_args()
    spec = load_procedure(DATA_DIR / "procedures" / "parliament_house.toml")
    city = load_city(spec.map_path)
    perch = plan_perch(city, spec.target(city), spec.perch).perches[0]
    roof = float(city.top_m[perch.building_index])
    zone = zone_for_perch(city, perch.building_index, perch.position_m[:2], 1.5)  # the zone, on the map
    hover = np.array([perch.position_m[0], perch.position_m[1], roof + 15.0])
    drift = Drift(hover[0] - 40.0, hover[1] + 25.0, 4.0)  # the vehicle's frame, off the map
    scan = simulate_scan(city, hover, drift, LidarParams(range_noise_m=0.005), seed=3, heading_deg=20.0)
    params = spec.check
    params = replace(params, filters=replace(params.filters, altitude_min_m=3.0, altitude_max_m=hover[2] - 1))
    report = check_landing(scan.xyz_vehicle, city, [zone], hover[:2], scan.geometry, params)
    m, z = report.match, report.zones[0]
    print(f"{len(scan.xyz_vehicle)} points; {'LAND' if report.land else 'DO NOT LAND'}: {report.reason}")
    print(f"  match r_pa {m.r_pa:.0%}, r_fspd {m.r_fspd:.0%}, yaw {m.yaw_deg:.2f} deg (the drift: 4.00 deg)")
    print(f"  zone inclination {z.inclination_deg:.1f} deg, roughness {z.roughness_mm:.0f} mm")
    print("  stages (ms): " + ", ".join(f"{k} {v * 1000:.0f}" for k, v in report.timing_s.items()))
    print(f"  picture: {draw_landing_report(scan.xyz_vehicle, report, city, args.out)}")


if __name__ == "__main__":
    main()
