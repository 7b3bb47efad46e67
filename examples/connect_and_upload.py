"""Connect to a vehicle and upload a mission file, verified by reading it back.

    python examples/connect_and_upload.py [MISSION.plan|.waypoints] [--connect URL]

Without ``--connect`` it starts Vantage's simulated copter in this process (no sockets);
without a file it uploads a small survey built with ``missions.items``. Calls block:
``upload`` returns when the vehicle's copy has been downloaded and compared.
"""

import argparse
import contextlib

from gcs.sim.config import SimConfig
from gcs.sim.in_process import start_simulated
from gcs.vehicle import Vehicle
from missions.formats import read_mission_file
from missions.items import Mission, takeoff, waypoint

HOME = (1.2841, 103.8515, 12.0)


def survey() -> Mission:
    legs = [waypoint(HOME[0] + 2e-5 * i, HOME[1] + 3e-5 * (i % 2), 30.0) for i in range(10)]
    return Mission((takeoff(HOME[0], HOME[1], 20.0), *legs), home=HOME)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", help="a .plan or .waypoints file (default: a small survey)")
    ap.add_argument("--connect", help="the vehicle's URL, e.g. udpin:127.0.0.1:14550 (default: a simulator)")
    args = ap.parse_args()
    mission = read_mission_file(args.file)["mission"] if args.file else survey()
    with contextlib.ExitStack() as stack:
        if args.connect:
            vehicle = stack.enter_context(Vehicle.connect(args.connect, wait_s=15.0))
        else:
            vehicle = stack.enter_context(start_simulated(None, SimConfig(speedup=10.0))).vehicle
        print(f"connected: vehicle {vehicle.info.system_id} ({vehicle.autopilot})")
        result = vehicle.upload(mission)
        print(f"uploaded {result.items} items, verified {result.verified}, in {result.seconds:.2f} s")


if __name__ == "__main__":
    main()
