"""``python -m gcs.payload``: the payload process that rides along ArduPilot SITL.

One TCP connection to a second SITL serial port (SERIAL1, MAVLink 2) carries everything:
SITL's truth and estimate in, the drifted GPS fix out (``DriftedGps``, as component 220,
MAV_COMP_ID_GPS), and the LiDAR component (``LidarNode``, 101). ArduPilot routes between
its ports: the GCS on SERIAL0 sees the LiDAR's heartbeat and announcements, and its
commands and FTP requests to component 101 are forwarded here.

``--record FILE`` writes JSON lines as they happen, flushed: every truth sample (the
pose by SITL's truth beside the autopilot's belief, armed, mode) and every scan's
pose, so a test or ``vantage demo --sitl`` can say where the vehicle truly went.
The process ends on SIGTERM or SIGINT, or when SITL has been silent for ``SILENT_S``.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from pathlib import Path

from gcs.link import open_connection
from gcs.mavlink import mavlink
from gcs.payload.drifted_gps import DriftedGps, GpsDrift
from gcs.payload.lidar_node import LidarNode
from gcs.payload.pose_watch import PoseWatch
from gcs.sim.components import LIDAR_COMPONENT
from planning.errors import ExitCode, VantageError

M = mavlink
SILENT_S = 30.0
STREAM_REQUEST_S = 3.0
STREAM_HZ = 10  # SITL time: SIMSTATE (truth) and the GPS fix made from it come this often


class PayloadNode:
    def __init__(self, args: argparse.Namespace) -> None:
        from missions.procedures.procedure_file import load_procedure
        from planning.city.load import load_city

        spec = load_procedure(args.procedure)
        city = load_city(spec.map_path, crs=spec.map_crs)
        home = spec.home_map_m(city)
        self.conn = open_connection(args.connect, system_id=args.system_id, component_id=LIDAR_COMPONENT)
        self.watch = PoseWatch(city.frame, home, args.system_id)
        gps_encoder = M.MAVLink(self.conn, srcSystem=args.system_id, srcComponent=M.MAV_COMP_ID_GPS)
        drift = GpsDrift((args.drift_east_m, args.drift_north_m), args.drift_ramp_s)
        self.gps = DriftedGps(gps_encoder, self.watch, args.home_amsl_m, drift)
        files = Path(args.files_dir)
        files.mkdir(parents=True, exist_ok=True)
        self.lidar = LidarNode(
            self.conn, city, self.watch, files, speedup=args.speedup, seed=args.seed, system_id=args.system_id
        )
        _ = self.lidar.world.mesh  # the ray-casting mesh is built now, not in the first scan
        self.record = open(args.record, "a", buffering=1) if args.record else None  # noqa: SIM115
        self.system_id = args.system_id
        self._stop = False

    def stop(self, *_args) -> None:
        self._stop = True

    def run(self) -> int:
        last_heard = time.monotonic()
        next_request = 0.0
        streams_seen = False
        scans_recorded = 0
        while not self._stop:
            now = time.monotonic()
            if not streams_seen and now >= next_request:
                next_request = now + STREAM_REQUEST_S
                self.conn.mav.request_data_stream_send(self.system_id, 1, M.MAV_DATA_STREAM_ALL, STREAM_HZ, 1)
            msg = self.conn.recv_match(blocking=True, timeout=0.01)
            if msg is not None and msg.get_type() != "BAD_DATA":
                news = self.watch.on_message(msg)
                if news is not None:
                    last_heard = now
                if news == "truth":
                    streams_seen = True
                    self.gps.on_truth()
                    self._record_pose()
                else:
                    self.lidar.handle(msg)
            self.lidar.tick()
            while scans_recorded < len(self.lidar.scans):
                self._write({"scan": self.lidar.scans[scans_recorded]})
                scans_recorded += 1
            if now - last_heard > SILENT_S:
                print(f"payload: no message from SITL for {SILENT_S:g} s; ending", file=sys.stderr)
                return 1
        return 0

    def _record_pose(self) -> None:
        pose = self.watch.pose()
        if pose is None:
            return
        self._write({**pose.as_dict(), "armed": self.watch.armed, "custom_mode": self.watch.custom_mode})

    def _write(self, row: dict) -> None:
        if self.record is not None:
            self.record.write(json.dumps(row) + "\n")

    def close(self) -> None:
        if self.record is not None:
            self.record.close()
        self.conn.close()


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m gcs.payload", description=__doc__.split("\n\n")[0])
    p.add_argument("--connect", required=True, help="SITL's second port, e.g. tcp:127.0.0.1:5762")
    p.add_argument("--procedure", required=True, help="the procedure flown: its map and home")
    p.add_argument("--files-dir", required=True, help="where scans are written and served from")
    p.add_argument("--record", help="JSON lines of truth, belief and scans")
    p.add_argument(
        "--speedup", type=float, default=1.0, help="SITL's --speedup (a scan lasts 4 s of its time)"
    )
    p.add_argument(
        "--home-amsl-m", type=float, default=0.0, help="home's altitude, as SITL's --home gives it"
    )
    p.add_argument("--drift-east-m", type=float, default=0.0)
    p.add_argument("--drift-north-m", type=float, default=0.0)
    p.add_argument(
        "--drift-ramp-s", type=float, default=15.0, help="SITL seconds the offset takes to build up"
    )
    p.add_argument("--seed", type=int, default=0, help="range noise and clutter")
    p.add_argument("--system-id", type=int, default=1)
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        node = PayloadNode(args)
    except (VantageError, OSError) as exc:  # a bad procedure, no SITL on that port: one line
        print(f"payload: {exc}", file=sys.stderr)
        return int(getattr(exc, "exit_code", ExitCode.NO_VEHICLE))

    def end(*_args) -> None:
        # raised, not only flagged: a signal that lands while pymavlink sleeps between its
        # TCP reconnect tries (SITL gone first) would otherwise wait out 1 s tries
        node.stop()
        raise SystemExit(0)

    signal.signal(signal.SIGTERM, end)
    signal.signal(signal.SIGINT, end)
    try:
        return node.run()
    finally:
        node.close()
