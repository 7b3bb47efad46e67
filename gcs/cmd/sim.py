"""``vantage sim``: a simulated copter or plane on a MAVLink link, as SITL would be.

The default link is the one ArduPilot's SITL uses: the vehicle sends to
``udpout:127.0.0.1:14550`` and a GCS listens there (``--connect udp:127.0.0.1:14550``).
Run several with distinct ``--sysid`` and ports for a multi-UAV mission. It runs until
Ctrl-C, SIGTERM or ``--duration`` and then prints what happened (signing rejections,
crash, distance flown).
"""

from __future__ import annotations

import argparse
import signal
import threading
import time

from gcs.cmd.args import floats, integer_within, number_within
from gcs.cmd.output import print_json
from gcs.cmd.stop_signals import STOP_SIGNALS
from missions.airframe import Airframe
from missions.autopilot import FLOWN, Autopilot
from planning.errors import ExitCode, InputError


def _city(path: str):
    from gcs.defaults import DEFAULT_MAP
    from planning.city.load import load_city

    if path == "none":
        return None
    return load_city(path or DEFAULT_MAP)


def run(args: argparse.Namespace) -> int:
    from gcs.signing import read_signing_key
    from gcs.sim.config import SimConfig
    from gcs.sim.estimate import DriftParams
    from gcs.sim.lidar import LidarParams
    from gcs.sim.vehicle import SimVehicle
    from gcs.urls import UrlRole, open_connection

    if not 0.05 <= args.lidar_step_deg <= 5.0 or not 0.0 <= args.lidar_noise_m <= 0.5:
        raise InputError("--lidar-step-deg must be within 0.05..5 and --lidar-noise-m within 0..0.5")
    if not 1 <= args.sysid <= 254:
        raise InputError(f"--sysid must be within 1..254, got {args.sysid}")
    key = read_signing_key(args.signing_key) if args.signing_key else None
    city = _city(args.map)
    home = None
    if args.home:
        lat, lon = floats(args.home, 2, "--home")
        if city is None:
            raise InputError("--home needs a map (the simulator places home in the map's frame)")
        x, y, _ = city.frame.to_local(lat, lon)
        home = (float(x), float(y))
    config = SimConfig(
        vehicle=args.vehicle,
        autopilot=args.autopilot,
        home_map_m=home,
        speedup=args.speedup,
        gps_denied=args.gps_denied,
        drift=DriftParams(args.drift_max_m, args.drift_yaw_max_deg, args.seed),
        files_dir=args.files,
        lidar=LidarParams(angular_step_deg=args.lidar_step_deg, range_noise_m=args.lidar_noise_m),
        seed=args.seed,
    )
    conn = open_connection(args.connect, system_id=args.sysid, component_id=1, role=UrlRole.VEHICLE)
    sim = SimVehicle(conn, city, config, signing_key=key)
    stop = threading.Event()
    for sig in STOP_SIGNALS:  # Ctrl-C, SIGTERM, a closed terminal: stopped, exit 130 (the table)
        signal.signal(sig, lambda *_: stop.set())
    lat, lon, _alt = sim.estimate.map_frame.to_geodetic(sim.estimate.home_m)
    if not args.json:
        where = "GPS-denied, drifting frame" if args.gps_denied else "GPS"
        print(
            f"sim: {args.vehicle} ({args.autopilot}) sysid {args.sysid} at {lat:.6f}, {lon:.6f} "
            f"({where}) on {args.connect}, x{args.speedup:g}; Ctrl-C stops",
            flush=True,
        )
    started = time.monotonic()
    sim.start()
    try:
        while not stop.wait(0.2):
            if args.duration and time.monotonic() - started >= args.duration:
                break
    finally:
        sim.stop()
    summary = {
        "sysid": args.sysid,
        "vehicle": args.vehicle,
        "autopilot": args.autopilot,
        "distance_m": round(sim.kin.distance_m, 1),
        "crashed": sim.kin.crashed,
        "missions_uploaded": sim.missions.uploads_completed,
        "scans": sim.lidar.count,
        "photos": sim.photos.taken,
        "signing": sim.gate.counts.as_dict() if sim.gate is not None else None,
    }
    if args.json:
        print_json(summary)
    else:
        print(
            f"sim: stopped after {time.monotonic() - started:.0f} s; flew {summary['distance_m']} m"
            + (f"; CRASHED: {sim.kin.crashed}" if sim.kin.crashed else "")
            + (f"; signing {summary['signing']}" if key is not None else "")
        )
    return ExitCode.CANCELLED if stop.is_set() else ExitCode.OK


def add_parser(sub, help: str) -> None:
    p = sub.add_parser("sim", help=help)
    p.add_argument("--vehicle", choices=[a.value for a in Airframe], default=Airframe.COPTER.value)
    p.add_argument("--connect", default="udpout:127.0.0.1:14550", help="where the vehicle talks (as SITL)")
    p.add_argument("--autopilot", type=Autopilot, choices=FLOWN, default=Autopilot.ARDUPILOT)
    p.add_argument("--map", default="", help="OSM/GeoJSON map whose buildings it flies among ('none': empty)")
    p.add_argument("--home", metavar="LAT,LON", help="where it starts (default: a free spot mid-map)")
    p.add_argument(
        "--speedup", type=number_within(0.1, 100, "x"), default=1.0, help="simulated seconds per wall second"
    )
    p.add_argument("--gps-denied", action="store_true", help="fly on a drifting local estimate, no GPS")
    p.add_argument(
        "--drift-max-m", type=number_within(0, 100, "m"), default=6.0, help="GPS-denied offset bound"
    )
    p.add_argument(
        "--drift-yaw-max-deg",
        type=number_within(0, 45, "deg"),
        default=8.0,
        help="GPS-denied heading error bound",
    )
    p.add_argument(
        "--seed", type=integer_within(0, 2**32 - 1, "a seed"), default=0, help="drift and LiDAR noise seed"
    )
    p.add_argument(
        "--lidar-step-deg",
        type=number_within(0.05, 10, "deg"),
        default=0.5,
        help="the LiDAR's angular resolution",
    )
    p.add_argument(
        "--lidar-noise-m",
        type=number_within(0, 1, "m"),
        default=0.005,
        help="the LiDAR's range noise (1 sigma)",
    )
    p.add_argument("--signing-key", metavar="FILE", help="accept only commands signed with this key")
    p.add_argument("--sysid", type=integer_within(1, 255, "a system id"), default=1)
    p.add_argument("--files", metavar="DIR", help="directory served over MAVLink FTP (scans land here)")
    p.add_argument(
        "--duration",
        type=number_within(0, 1e6, "s"),
        default=0.0,
        help="stop after this many seconds (0: run)",
    )
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)
