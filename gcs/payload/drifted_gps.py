"""A position source that drifts the way a GPS-denied estimate does, fed to a real autopilot.

SITL offers a GPS glitch (``SIM_GPS_GLITCH_*``: an offset, no rotation) and nothing that
turns the frame. A visual-odometry frame is both offset and turned, and consistently so:
positions, velocities and heading all in one rotated frame. So the autopilot is given
its GPS over MAVLink (``GPS_TYPE 14``, GPS_INPUT) from SITL's truth, turned about home by
the heading error its compass was given (``COMPASS_DEC`` set off the true declination,
``COMPASS_AUTODEC 0``), and offset by ``offset_m``, ramped in during the climb-out as an
odometry error grows. The EKF then believes a world turned by that angle and shifted by
that offset: its LOCAL_POSITION_NED, its heading and its flight all live in the drifted
frame, and only matching roof contours to the map can say where it truly is.

The rotation angle is measured, not assumed: while the vehicle is disarmed it follows
the autopilot's heading error (believed minus SITL's true heading); it is frozen at
arming. The GPS velocity is the slope of the last half second of true positions.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from gcs.mavlink import mavlink
from gcs.payload.pose_watch import PoseWatch
from planning.geo import LocalFrame, rotate_deg

M = mavlink
# the fields not given: vertical velocity (the EKF then fuses 2D velocity and baro height)
IGNORED = M.GPS_INPUT_IGNORE_FLAG_VEL_VERT
VELOCITY_WINDOW_MS = 500


@dataclass(frozen=True)
class GpsDrift:
    offset_m: tuple[float, float] = (0.0, 0.0)  # east, north, reached ``ramp_s`` after the climb-out starts
    ramp_s: float = 15.0  # SITL time
    start_above_m: float = 3.0  # the ramp starts when the armed vehicle is this high above home


class DriftedGps:
    def __init__(self, encoder, watch: PoseWatch, home_amsl_m: float, drift: GpsDrift) -> None:
        self.encoder, self.watch, self.drift = encoder, watch, drift
        self.frame: LocalFrame = watch.map_frame
        self.home_xy = watch.home_m[:2].copy()
        self.home_amsl_m = home_amsl_m
        self.rotation_deg = 0.0  # counter-clockwise, the frame the autopilot is made to believe
        self._ramp_start_ms: int | None = None
        self._track: deque[tuple[int, np.ndarray]] = deque()
        self.sent = 0

    def offset_now(self, boot_ms: int) -> tuple[np.ndarray, np.ndarray]:
        """The offset (m) and its rate (m/s) at SITL time ``boot_ms``."""
        d = self.drift
        full = np.array(d.offset_m, float)
        if self._ramp_start_ms is None:
            return np.zeros(2), np.zeros(2)
        elapsed = (boot_ms - self._ramp_start_ms) / 1000.0
        if d.ramp_s <= 0 or elapsed >= d.ramp_s:
            return full, np.zeros(2)
        return full * max(elapsed, 0.0) / d.ramp_s, full / d.ramp_s

    def on_truth(self) -> None:
        """A new SIMSTATE has been read into the watch: send the GPS fix it makes."""
        w = self.watch
        truth = w.truth_xy
        if truth is None:
            return
        if not w.armed and w.heading_error_deg is not None:
            self.rotation_deg = -w.heading_error_deg
        if self._ramp_start_ms is None and w.armed and w.height_m > self.drift.start_above_m:
            self._ramp_start_ms = w.boot_ms
        self._track.append((w.boot_ms, truth))
        while self._track and w.boot_ms - self._track[0][0] > VELOCITY_WINDOW_MS:
            self._track.popleft()
        offset, rate = self.offset_now(w.boot_ms)
        fix = self.home_xy + rotate_deg(truth - self.home_xy, self.rotation_deg)[0] + offset
        velocity = rotate_deg(self._true_velocity(), self.rotation_deg)[0] + rate
        lat, lon, _ = self.frame.to_geodetic(np.array([fix[0], fix[1], 0.0]))
        self.encoder.gps_input_send(
            w.boot_ms * 1000,
            0,
            IGNORED,
            0,
            0,
            3,  # 3D fix
            round(float(lat) * 1e7),
            round(float(lon) * 1e7),
            float(self.home_amsl_m + w.height_m),
            0.8,
            1.2,
            float(velocity[1]),  # north
            float(velocity[0]),  # east
            0.0,
            0.2,
            0.4,
            0.8,
            14,
        )
        self.sent += 1

    def _true_velocity(self) -> np.ndarray:
        if len(self._track) < 3:
            return np.zeros(2)
        t = np.array([ms for ms, _ in self._track], float) / 1000.0
        if t[-1] - t[0] < 0.05:
            return np.zeros(2)
        xy = np.array([p for _, p in self._track])
        return np.polyfit(t - t[-1], xy, 1)[0]
