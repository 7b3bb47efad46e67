"""``vantage land-check CLOUD --map FILE --zone ... --prior X,Y``: where is the zone in this
scan, and may the vehicle land there (thesis ch. 4)?

Zones and the prior are in the map's own projected CRS when it has one (e.g. EPSG:28992
for the Delft data), otherwise in the map's local frame (metres east and north of the
origin that ``vantage map info`` prints). The cloud is in the vehicle's own frame.
"""

from __future__ import annotations

import argparse

import numpy as np

from gcs.cmd.args import floats, number_within, points
from gcs.cmd.map_args import add_map_crs_options, load_map
from gcs.cmd.output import print_json
from perception.cloud import read_cloud
from perception.params import FilterParams
from perception.pipeline import LandingCheckParams, check_landing
from perception.scan_geometry import ScanGeometry
from planning.atomic_file import check_writable
from planning.errors import ExitCode, InputError
from planning.geo import ProjectedToLocal
from planning.params import load_params


def run(args: argparse.Namespace) -> int:
    if args.png:
        check_writable(args.png)
    city = load_map(args.map, args)
    clouds = [read_cloud(c) for c in args.cloud]
    crs = city.report.source_crs
    to_local = ProjectedToLocal(crs, frame=city.frame) if crs else None

    def local(xy: np.ndarray) -> np.ndarray:
        return to_local.to_local(xy[:, 0], xy[:, 1])[:, :2] if to_local else xy

    zones = [local(np.asarray(points(z, 4, 2, "--zone"))) for z in args.zone]
    prior = local(np.asarray([floats(args.prior, 2, "--prior")]))[0]
    filters = load_params(FilterParams, args.params, table="filters")
    params = LandingCheckParams(filters=filters, search_radius_m=args.search_radius_m, matcher=args.matcher)
    sensor = None
    if args.sensor:
        if len(args.sensor) != len(clouds):
            raise InputError(f"one --sensor per cloud: {len(clouds)} clouds, {len(args.sensor)} --sensor")
        sensor = ScanGeometry.merged([_sensor(text) for text in args.sensor])
    xyz = np.vstack([c.xyz for c in clouds])
    city.tree  # noqa: B018 - indexes belong to loading
    report = check_landing(xyz, city, zones, prior, sensor, params)
    out = report.as_dict()
    out["cloud"] = {
        "file": args.cloud[0] if len(clouds) == 1 else list(args.cloud),
        "points": len(xyz),
        "non_finite_dropped": sum(c.dropped_non_finite for c in clouds),
    }
    if args.png:
        from perception.picture import draw_landing_report

        draw_landing_report(xyz, report, city, args.png)
    if args.json:
        print_json(out)
    else:
        m = report.match
        print(f"{'LAND' if report.land else 'DO NOT LAND'}: {report.reason}")
        if m is not None:
            print(
                f"  match  x {m.x_m:.2f} m, y {m.y_m:.2f} m, yaw {m.yaw_deg:.2f} deg, scale {m.scale:.3f}; "
                f"r_pa {m.r_pa:.0%}, r_fspd {m.r_fspd:.0%}, on the map {m.inlier_fraction:.0%}, "
                f"pinned by {m.support_m:.1f} m -> {'accepted' if m.accepted else 'rejected'}"
            )
        for z in report.zones:
            print(
                f"  zone {z.index}: {z.points} points, inclination {z.inclination_deg:.1f} deg, "
                f"roughness {z.roughness_mm:.0f} mm -> {'feasible' if z.feasible else 'not feasible'} "
                f"({z.reason})"
            )
        print("  stages (ms): " + ", ".join(f"{k} {v * 1000:.1f}" for k, v in report.timing_s.items()))
    return ExitCode.OK if report.land else ExitCode.NOT_FEASIBLE


def _sensor(text: str) -> ScanGeometry:
    xyz_yaw = floats(text, 4 if len(text.split(",")) == 4 else 3, "--sensor")
    return ScanGeometry(tuple(xyz_yaw[:3]), xyz_yaw[3] if len(xyz_yaw) == 4 else None)


def add_parser(sub) -> None:
    p = sub.add_parser("land-check", help="localize the landing zone in a LiDAR scan and vet it")
    p.add_argument(
        "cloud",
        nargs="+",
        help=".ply, .pcd, .las, .laz, .npz or .xyz, in the vehicle's frame; several scans from one hover"
        " (the vehicle turned between them) are checked as one",
    )
    p.add_argument("--map", required=True)
    add_map_crs_options(p)
    p.add_argument(
        "--zone",
        action="append",
        required=True,
        metavar="X,Y;X,Y;X,Y;X,Y",
        help="a preselected landing zone (repeat for several), map coordinates",
    )
    p.add_argument(
        "--prior", required=True, metavar="X,Y", help="roughly where the scan was taken, map coordinates"
    )
    p.add_argument(
        "--sensor",
        action="append",
        metavar="X,Y,Z[,YAW]",
        help="the LiDAR's position and its sweep's heading (deg), cloud frame, one per cloud; drops"
        " coverage edges",
    )
    p.add_argument(
        "--matcher", choices=["fast", "thesis"], default="fast", help="fast (default) or the thesis baseline"
    )
    p.add_argument(
        "--search-radius-m",
        type=number_within(0.5, 500.0, "m"),
        default=10.0,
        help="how far from --prior the scan may sit (default 10 m)",
    )
    p.add_argument("--params", help="TOML file with a [filters] table")
    p.add_argument("--json", action="store_true")
    p.add_argument("--png", help="write a picture of the check")
    p.set_defaults(func=run)
