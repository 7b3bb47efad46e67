"""``vantage land-check CLOUD --map FILE --zone ... --prior X,Y``: where is the zone in this
scan, and may the vehicle land there (thesis ch. 4)?

Zones and the prior are in the map's own projected CRS when it has one (e.g. EPSG:28992
for the Delft data), otherwise in the map's local frame (metres east and north of the
origin that ``vantage map info`` prints). The cloud is in the vehicle's own frame. The
match comes back in the frame the zones went in (``planning.map_frame``): a cloud point
p lies in the map at scale * R(yaw) p + (x, y), yaw counter-clockwise from the frame's
east axis, so against its north. ``--params`` takes the check's tables
(``perception.params_file``); ``--print-params`` writes them with their defaults.
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np

from gcs.cmd.args import floats, number_within, points
from gcs.cmd.map_args import add_map_crs_options, load_map
from gcs.cmd.output import print_json
from perception.cloud import read_cloud
from perception.params_file import defaults_toml, load_check_params
from perception.pipeline import LandingReport, check_landing
from perception.scan_geometry import ScanGeometry
from planning.atomic_file import check_writable
from planning.city.on_map import check_near_map
from planning.errors import ExitCode, InputError
from planning.map_frame import MapFrame


def run(args: argparse.Namespace) -> int:
    if args.print_params:
        print(defaults_toml(load_check_params(args.params)), end="")
        return ExitCode.OK
    missing = [name for name, given in _required(args).items() if not given]
    if missing:
        raise InputError(f"land-check needs {', '.join(missing)} (or --print-params)")
    params = load_check_params(args.params, search_radius_m=args.search_radius_m, matcher=args.matcher)
    if args.png:
        check_writable(args.png)
    city = load_map(args.map, args)
    clouds = [read_cloud(c) for c in args.cloud]
    frame = MapFrame.of(city)
    zones = [frame.to_local(points(z, 4, 2, "--zone")) for z in args.zone]
    prior = frame.to_local([floats(args.prior, 2, "--prior")])[0]
    in_frame = f"(in {frame.name})"
    check_near_map(city, prior, f"--prior {args.prior} {in_frame}")
    for text, zone in zip(args.zone, zones, strict=True):
        check_near_map(city, zone.mean(axis=0), f"--zone {text} {in_frame}")
    sensor = None
    if args.sensor:
        if len(args.sensor) != len(clouds):
            raise InputError(f"one --sensor per cloud: {len(clouds)} clouds, {len(args.sensor)} --sensor")
        sensor = ScanGeometry.merged([_sensor(text) for text in args.sensor])
    xyz = np.vstack([c.xyz for c in clouds])
    city.build_indexes()
    local = check_landing(xyz, city, zones, prior, sensor, params)
    report = in_map_frame(local, frame)
    out = {"frame": frame.as_dict(), **report.as_dict()}
    out["cloud"] = {
        "file": args.cloud[0] if len(clouds) == 1 else list(args.cloud),
        "points": len(xyz),
        "non_finite_dropped": sum(c.dropped_non_finite for c in clouds),
    }
    if args.png:
        from perception.picture import draw_landing_report

        draw_landing_report(xyz, local, city, args.png)  # the city's footprints are in its local frame
    if args.json:
        print_json(out)
    else:
        m = report.match
        print(f"{'LAND' if report.land else 'DO NOT LAND'}: {report.reason}")
        print(f"  frame  {frame.describe()}")
        if report.band is not None:
            print(f"  band   {report.band.describe()}")
        if m is not None and not m.posed:
            print(f"  match  none ({m.reason})")
        elif m is not None:
            print(
                f"  match  x {m.x_m:.3f} m, y {m.y_m:.3f} m, yaw {m.yaw_deg:.3f} deg, scale {m.scale:.5f}; "
                f"r_pa {m.r_pa:.0%}, r_fspd {m.r_fspd:.0%}, on the map {m.inlier_fraction:.0%}, "
                f"pinned by {m.support_m:.1f} m -> {'accepted' if m.accepted else 'rejected'}"
            )
            if m.eaves_applied:
                eaves = f"{m.eaves_m:.2f} +- {m.eaves_sigma_m:.2f} m"
                print(f"  eaves  the roofs overhang the map's wall lines by {eaves}")
        for z in report.zones:
            print(
                f"  zone {z.index}: {z.points} points, inclination {z.inclination_deg:.1f} deg, "
                f"roughness {z.roughness_mm:.0f} mm -> {'feasible' if z.feasible else 'not feasible'} "
                f"({z.reason})"
            )
        stages = list(report.timing_s.items())
        turn = [k for k, _ in stages].index("total") + 1  # after the total: what ran beside (its thread)
        line = ", ".join(f"{k} {v * 1000:.1f}" for k, v in stages[:turn])
        beside = ", ".join(f"{k} {v * 1000:.1f}" for k, v in stages[turn:])
        print(f"  stages (ms): {line}" + (f"; beside them, on the second core: {beside}" if beside else ""))
    return ExitCode.OK if report.land else ExitCode.NOT_FEASIBLE


def in_map_frame(report: LandingReport, frame: MapFrame) -> LandingReport:
    """The report with its match carried from the local frame into the map's (its zones
    stay in the cloud's frame, where the vehicle lands)."""
    if report.match is None or frame.crs is None:
        return report
    # a match rests on at least MIN_OUTLINE_EDGES of outline: its extent is the probe
    return replace(report, match=report.match.expressed(frame.from_local, report.edges_cloud.reshape(-1, 2)))


def _required(args: argparse.Namespace) -> dict[str, bool]:
    return {
        "a CLOUD": bool(args.cloud),
        "--map": bool(args.map),
        "--zone": bool(args.zone),
        "--prior": bool(args.prior),
    }


def _sensor(text: str) -> ScanGeometry:
    xyz_yaw = floats(text, 4 if len(text.split(",")) == 4 else 3, "--sensor")
    return ScanGeometry(tuple(xyz_yaw[:3]), xyz_yaw[3] if len(xyz_yaw) == 4 else None)


def add_parser(sub, help: str) -> None:
    p = sub.add_parser("land-check", help=help)
    p.add_argument(
        "cloud",
        nargs="*",
        help=".ply, .pcd, .las, .laz, .npz or .xyz, in the vehicle's frame; several scans from one hover"
        " (the vehicle turned between them) are checked as one",
    )
    p.add_argument("--map", help="the offline map (OSM, GeoJSON, CityJSON); zones and prior are in its CRS")
    add_map_crs_options(p)
    p.add_argument(
        "--zone",
        action="append",
        metavar="X,Y;X,Y;X,Y;X,Y",
        help="a preselected landing zone (repeat for several), map coordinates",
    )
    p.add_argument(
        "--prior",
        metavar="X,Y",
        help="roughly where the scan was taken, map coordinates (where --sensor was, else mid-cloud)",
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
    p.add_argument(
        "--params",
        metavar="FILE",
        help="TOML with any of the check's tables [filters] [contour] [match] [zone], as in procedure files",
    )
    p.add_argument(
        "--print-params",
        action="store_true",
        help="write every parameter of the check (with --params: as that file sets them) and exit",
    )
    p.add_argument("--json", action="store_true")
    p.add_argument("--png", help="write a picture of the check")
    p.set_defaults(func=run)
