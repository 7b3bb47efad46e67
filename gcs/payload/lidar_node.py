"""The tilting LiDAR as its own MAVLink component, riding along a real autopilot.

It answers as component 101 (MAV_COMP_ID_CAMERA2) of the vehicle's system, with its own
heartbeat, exactly as the built-in simulator's LiDAR does: IMAGE_START_CAPTURE starts a
scan, CAMERA_IMAGE_CAPTURED announces it with an ``mftp://[;comp=101]`` URL, REQUEST_MESSAGE
gives the capture status or a lost announcement again, and MAVLink FTP serves the PLY and
its JSON sidecar. The scanning (``gcs.sim.payload.Lidar``, ``gcs.sim.lidar``), the FTP
server and the camera protocol's memory are the simulator's own classes, so the GCS
cannot tell the two apart. The scan is cast from SITL's truth and written in the frame the
autopilot believes (``PoseWatch``), which is what a LiDAR on a drifting vehicle delivers.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from types import SimpleNamespace

from gcs.conventions import Autopilot
from gcs.mavlink import mavlink
from gcs.payload.pose_watch import Pose, PoseWatch
from gcs.sim.captures import Captures
from gcs.sim.components import LIDAR_COMPONENT
from gcs.sim.config import SimConfig
from gcs.sim.estimate import Estimate
from gcs.sim.ftp_server import FtpServer
from gcs.sim.lidar import Drift, LidarParams
from gcs.sim.payload import Lidar
from gcs.sim.world import SimWorld
from planning.city.model import City
from planning.geo import wrap_deg

M = mavlink
HEARTBEAT_S = 1.0


class LidarNode:
    def __init__(
        self,
        conn,
        city: City,
        watch: PoseWatch,
        files_dir: str | Path,
        *,
        speedup: float = 1.0,
        params: LidarParams | None = None,
        clutter: bool = True,
        seed: int = 0,
        system_id: int = 1,
    ) -> None:
        self.watch, self.speedup, self.system_id = watch, speedup, system_id
        self.encoder = M.MAVLink(conn, srcSystem=system_id, srcComponent=LIDAR_COMPONENT)
        self.world = SimWorld(city)
        nominal = Estimate(city.frame, watch.home_m)
        # the simulator's own LiDAR (the thesis's quiet one), so the two scan alike
        params = params or SimConfig().lidar
        self.lidar = Lidar(self.world, nominal, params, Path(files_dir), clutter, seed)
        self.ftp = FtpServer(SimpleNamespace(mav=self.encoder), files_dir, Autopilot.ARDUPILOT)
        self.captures = Captures()
        self.scans: list[dict] = []  # each finished scan: what it was cast from, for the rig's record
        self._running: dict[int, tuple[Pose, Drift]] = {}  # scan index -> the pose it is cast from
        self._next_heartbeat = 0.0
        self._retry = False

    @property
    def boot_ms(self) -> int:
        """The vehicle's clock (the autopilot's time_boot_ms), as its components stamp with."""
        return self.watch.boot_ms

    # --- incoming ------------------------------------------------------------------------
    def handle(self, msg) -> bool:
        """Take a message meant for the LiDAR (True) or leave it (False)."""
        kind = msg.get_type()
        if kind == "FILE_TRANSFER_PROTOCOL":
            return msg.target_component == LIDAR_COMPONENT and self.ftp.handle(msg)
        if kind != "COMMAND_LONG":
            return False
        if msg.target_system != self.system_id or msg.target_component != LIDAR_COMPONENT:
            return False
        self._retry = msg.confirmation > 0
        result = self._command(msg.command, [msg.param1, msg.param2, msg.param3])
        self.encoder.send(
            self.encoder.command_ack_encode(
                msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
            )
        )
        return True

    def _command(self, command: int, p: list[float]) -> int:
        if command == M.MAV_CMD_REQUEST_MESSAGE:
            answer = self.captures.answer_request(
                self.encoder, self.boot_ms, self.lidar.count, int(p[0]), int(p[1])
            )
            if answer is None:
                return M.MAV_RESULT_DENIED
            self.encoder.send(answer)
            return M.MAV_RESULT_ACCEPTED
        if command != M.MAV_CMD_IMAGE_START_CAPTURE:
            return M.MAV_RESULT_UNSUPPORTED
        if self.lidar.busy and self._retry:
            return M.MAV_RESULT_ACCEPTED  # the scan running is this command's
        pose = self.watch.pose()
        if pose is None:
            return M.MAV_RESULT_TEMPORARILY_REJECTED  # no truth or no estimate yet
        drift = pose.drift()
        belief = Estimate.observed(self.world.city.frame, self.watch.home_m, drift)
        index = self.lidar.trigger(pose.true_map_m, pose.true_heading_deg, self.speedup, belief)
        if index is None:
            return M.MAV_RESULT_TEMPORARILY_REJECTED
        self._running[index] = (pose, drift)
        return M.MAV_RESULT_ACCEPTED

    def _finished(self, index: int) -> None:
        """Record the scan with how far the vehicle truly moved and turned while it lasted:
        the scan is cast from its first pose, so a vehicle that moved in it would have
        smeared a real one (a procedure must hold still to scan)."""
        started = self._running.pop(index, None)
        if started is None:
            return
        start, drift = started
        record = {"index": index, **start.as_dict(), "drift": drift.as_dict()}
        end = self.watch.pose()
        if end is not None:
            moved = math.dist(start.true_map_m, end.true_map_m)
            turned = abs(wrap_deg(end.true_heading_deg - start.true_heading_deg))
            record["moved_during_m"], record["turned_during_deg"] = round(moved, 3), round(turned, 2)
        self.scans.append(record)

    # --- outgoing ------------------------------------------------------------------------
    def tick(self) -> None:
        """Heartbeat, FTP bursts, and the announcement of finished scans."""
        now = time.monotonic()
        if now >= self._next_heartbeat:
            self._next_heartbeat = now + HEARTBEAT_S
            self.encoder.heartbeat_send(M.MAV_TYPE_CAMERA, M.MAV_AUTOPILOT_INVALID, 0, 0, M.MAV_STATE_ACTIVE)
        self.ftp.tick()
        done, errors = self.lidar.finished()
        for scan in done:
            self._finished(scan.index)
            self._announce(scan.index - 1, f"mftp://[;comp={LIDAR_COMPONENT}]{scan.remote_path}", True)
        for _text in errors:
            self._finished(self.lidar.count)
            self._announce(self.lidar.count - 1, "", False)

    def _announce(self, index: int, url: str, ok: bool) -> None:
        w = self.watch
        g = w.global_position
        heading = w.local_heading_deg if w.local_heading_deg is not None else 0.0
        msg = self.captures.captured(
            self.encoder,
            self.boot_ms,
            index,
            url,
            ok,
            g if g is not None else (0.0, 0.0, 0.0),
            w.height_m,
            (0.0, 0.0, heading),
        )
        self.encoder.send(msg)
