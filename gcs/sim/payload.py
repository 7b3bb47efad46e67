"""What the simulated vehicle carries: a gimbaled camera and the tilting LiDAR.

The gimbal points where it is told (pitch, yaw relative to the vehicle) or, with a
region of interest, at that point, as ArduPilot's mount does; its attitude is reported
in the earth frame. The camera counts photos (on command, at an interval, or every so
many metres as DO_SET_CAM_TRIGG_DIST asks). The LiDAR takes a scan on command in a
worker thread (ray casts take a fraction of a second; the scan itself lasts
``LidarParams.scan_s`` of simulated time), writes it as PLY in the vehicle's local
frame with a JSON sidecar saying where the sensor was, and reports it when done.
"""

from __future__ import annotations

import json
import math
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gcs.sim.estimate import Estimate
from gcs.sim.kinematics import bearing_deg
from gcs.sim.lidar import LidarParams, simulate_scan
from gcs.sim.world import SimWorld
from perception.cloud import PointCloud, write_cloud
from planning.geo import wrap_deg

SCAN_DIR = "scans"


def euler_quaternion(roll_deg: float, pitch_deg: float, yaw_deg: float) -> tuple[float, float, float, float]:
    """(w, x, y, z) of a ZYX (yaw, pitch, roll) rotation, as MAVLink's q fields."""
    r, p, y = (math.radians(v) / 2 for v in (roll_deg, pitch_deg, yaw_deg))
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


class Gimbal:
    PITCH_RANGE_DEG = (-90.0, 30.0)

    def __init__(self) -> None:
        self.pitch_deg = 0.0
        self.yaw_body_deg = 0.0
        self.roi_map_m: np.ndarray | None = None

    def command(self, pitch_deg: float | None, yaw_body_deg: float | None) -> None:
        self.roi_map_m = None
        if pitch_deg is not None and math.isfinite(pitch_deg):
            self.pitch_deg = min(max(pitch_deg, self.PITCH_RANGE_DEG[0]), self.PITCH_RANGE_DEG[1])
        if yaw_body_deg is not None and math.isfinite(yaw_body_deg):
            self.yaw_body_deg = wrap_deg(yaw_body_deg)

    def update(self, position_m: np.ndarray, heading_deg: float) -> None:
        if self.roi_map_m is None:
            return
        d = self.roi_map_m - position_m
        horizontal = math.hypot(d[0], d[1])
        self.pitch_deg = max(self.PITCH_RANGE_DEG[0], math.degrees(math.atan2(d[2], max(horizontal, 1e-6))))
        self.yaw_body_deg = wrap_deg(bearing_deg(d[0], d[1]) - heading_deg)

    def earth_yaw_deg(self, heading_deg: float) -> float:
        return (heading_deg + self.yaw_body_deg) % 360


@dataclass
class Photos:
    taken: int = 0
    interval_s: float = 0.0
    remaining: int = 0
    next_s: float = math.inf
    every_m: float = 0.0
    next_m: float = math.inf

    def start(self, interval_s: float, count: int, now_s: float) -> int:
        """Take the first at once; the rest every ``interval_s`` (count 0: until stopped)."""
        self.interval_s = interval_s
        self.remaining = (count - 1) if count > 0 else -1
        self.next_s = now_s + interval_s if interval_s > 0 and self.remaining != 0 else math.inf
        self.taken += 1
        return 1

    def by_distance(self, every_m: float, distance_m: float, now: bool) -> int:
        self.every_m = every_m
        self.next_m = distance_m + every_m if every_m > 0 else math.inf
        if now and every_m > 0:
            self.taken += 1
            return 1
        return 0

    def due(self, now_s: float, distance_m: float) -> int:
        n = 0
        while now_s >= self.next_s and self.remaining != 0:
            n += 1
            self.remaining -= 1
            self.next_s = self.next_s + self.interval_s if self.remaining != 0 else math.inf
        while distance_m >= self.next_m:
            n += 1
            self.next_m += self.every_m
        self.taken += n
        return n


@dataclass(frozen=True)
class ScanDone:
    index: int
    remote_path: str  # under the FTP root
    points: int
    sensor_local_m: tuple[float, float, float]
    position_map_m: tuple[float, float, float]  # truth, for logs and tests


class Lidar:
    def __init__(
        self,
        world: SimWorld,
        estimate: Estimate,
        params: LidarParams,
        files_dir: Path,
        clutter: bool = True,
        seed: int = 0,
    ) -> None:
        self.world, self.estimate, self.params = world, estimate, params
        self.dir = Path(files_dir) / SCAN_DIR
        self.dir.mkdir(parents=True, exist_ok=True)
        self.clutter, self.seed = clutter, seed
        self.count = 0
        self.busy = False
        # things put in the scene after the map was made (a test's parked van on the zone)
        self.obstacles: list[tuple[np.ndarray, np.ndarray]] = []
        self._done: list[ScanDone] = []
        self._errors: list[str] = []
        self._lock = threading.Lock()

    def trigger(
        self, position_map_m: np.ndarray, heading_deg: float, speedup: float, estimate: Estimate | None = None
    ) -> int | None:
        """Start a scan from the true pose; its index, or None while one is running.
        ``estimate`` is the vehicle's belief at this moment where it is not the one the
        LiDAR was made with (the payload riding along SITL measures it per scan)."""
        if self.busy or self.world.city is None:
            return None
        self.busy = True
        self.count += 1
        index = self.count
        args = (
            index,
            np.array(position_map_m, float),
            float(heading_deg),
            speedup,
            estimate or self.estimate,
        )
        threading.Thread(target=self._scan, args=args, name=f"lidar-scan-{index}", daemon=True).start()
        return index

    def finished(self) -> tuple[list[ScanDone], list[str]]:
        with self._lock:
            done, errors = self._done, self._errors
            self._done, self._errors = [], []
        return done, errors

    def _scan(
        self, index: int, hover_map: np.ndarray, heading_deg: float, speedup: float, estimate: Estimate
    ) -> None:
        started = time.monotonic()
        try:
            scan = simulate_scan(
                self.world.city,
                hover_map,
                estimate.drift,
                self.params,
                seed=self.seed * 7919 + index,
                mesh=self.world.mesh,
                clutter=self.clutter,
                heading_deg=heading_deg,
                extra=tuple(self.obstacles),
            )
            local = scan.xyz_vehicle.copy()  # the drifted frame; heights relative to home
            local[:, 2] -= estimate.home_m[2]
            sensor = estimate.local_from_map(hover_map)
            name = f"scan_{index:04d}"
            write_cloud(self.dir / f"{name}.ply", PointCloud(local, {}))
            meta = {
                "frame": "vehicle local ENU (x east, y north, z up), the origin of LOCAL_POSITION_NED",
                "sensor_local_m": [round(float(v), 3) for v in sensor],
                "heading_local_deg": round(estimate.local_heading_deg(heading_deg), 2),
                # perception.ScanGeometry's yaw: the along-track axis, counter-clockwise from local x
                "scanner_yaw_deg": round((90.0 - estimate.local_heading_deg(heading_deg)) % 360, 2),
                "tilt_max_deg": self.params.tilt_range_deg,
                "range_max_m": self.params.range_max_m,
                "points": len(local),
            }
            (self.dir / f"{name}.json").write_text(json.dumps(meta, indent=1))
            # the scan lasts scan_s of simulated time; do not report it sooner
            remaining = self.params.scan_s / speedup - (time.monotonic() - started)
            if remaining > 0:
                time.sleep(remaining)
            done = ScanDone(index, f"/{SCAN_DIR}/{name}.ply", len(local), tuple(sensor), tuple(hover_map))
            with self._lock:
                self._done.append(done)
        except Exception as exc:  # reported to the GCS as a failed capture, never lost
            with self._lock:
                self._errors.append(f"scan {index}: {exc}")
        finally:
            self.busy = False
