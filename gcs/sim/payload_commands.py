"""The camera's, the gimbal's and the LiDAR's commands on the simulated vehicle: sent to
their own components (100, 101), or to the autopilot as a mission's DO items.

Apart from ``CommandServer`` because they drive the payloads (``gcs.sim.payload``), not
the flight; the server's table takes ``handlers`` as they are.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from gcs.mavlink import mavlink
from gcs.sim.components import LIDAR_COMPONENT

if TYPE_CHECKING:
    from gcs.sim.vehicle import SimVehicle

M = mavlink
Answer = tuple[int, str]  # (MAV_RESULT, the text that explains it; "" for none)
ACCEPTED: Answer = (M.MAV_RESULT_ACCEPTED, "")
DENIED: Answer = (M.MAV_RESULT_DENIED, "")


def answer_of(done: bool) -> Answer:
    return ACCEPTED if done else DENIED


class PayloadCommands:
    def __init__(self, vehicle: SimVehicle, is_retry: Callable[[], bool]) -> None:
        self.v, self.is_retry = vehicle, is_retry
        self.handlers: dict[int, Callable[[list[float], int], Answer]] = {
            M.MAV_CMD_DO_SET_ROI_LOCATION: self._roi,
            M.MAV_CMD_DO_SET_ROI: self._roi,
            M.MAV_CMD_DO_SET_ROI_NONE: self._roi_none,
            M.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW: lambda p, _f: self._point(p[0], p[1]),
            M.MAV_CMD_DO_MOUNT_CONTROL: lambda p, _f: self._point(p[0], p[2]),  # pitch, roll, yaw
            M.MAV_CMD_DO_DIGICAM_CONTROL: self._digicam,
            M.MAV_CMD_IMAGE_START_CAPTURE: self._image_start_capture,
            M.MAV_CMD_DO_SET_CAM_TRIGG_DIST: self._trigger_distance,
        }

    def component_command(self, component: int, command: int, params: list[float]) -> Answer:
        if command == M.MAV_CMD_REQUEST_MESSAGE:
            return answer_of(self.v.streams.payload_message(component, int(params[0]), int(params[1])))
        if command != M.MAV_CMD_IMAGE_START_CAPTURE:
            return M.MAV_RESULT_UNSUPPORTED, ""
        if component == LIDAR_COMPONENT:
            return self._start_scan()
        return self._photos(params[1], int(params[2]))

    # --- payloads --------------------------------------------------------------------------
    def _roi(self, p: list[float], frame: int) -> Answer:
        target = self.v.frames.global_target(p[4], p[5], p[6], frame)
        if target is None:
            return M.MAV_RESULT_FAILED, "ROI: no position estimate origin"
        self.v.gimbal.roi_map_m = target
        return ACCEPTED

    def _roi_none(self, _p: list[float], _frame: int) -> Answer:
        self.v.gimbal.roi_map_m = None
        return ACCEPTED

    def _point(self, pitch_deg: float, yaw_deg: float) -> Answer:
        self.v.gimbal.command(pitch_deg, yaw_deg)
        return ACCEPTED

    def _photos(self, interval_s: float, count: int) -> Answer:
        self.v.photos.start(interval_s, count, self.v.sim_time_s)
        self.v.photo_captured()
        return ACCEPTED

    def _digicam(self, p: list[float], _frame: int) -> Answer:  # camera protocol v1: param 5 shoots
        return self._photos(0.0, 1) if p[4] >= 1 else ACCEPTED

    def _image_start_capture(
        self, p: list[float], _frame: int
    ) -> Answer:  # from a mission: p1 names the camera
        return self._start_scan() if int(p[0]) == LIDAR_COMPONENT else self._photos(p[1], int(p[2]))

    def _trigger_distance(self, p: list[float], _frame: int) -> Answer:
        if self.v.photos.by_distance(p[0], self.v.kin.distance_m, bool(p[2])):
            self.v.photo_captured()
        return ACCEPTED

    def _start_scan(self) -> Answer:
        v = self.v
        if v.world.city is None:
            return M.MAV_RESULT_FAILED, "LiDAR: no map loaded to scan"
        if v.lidar.busy and self.is_retry():
            return ACCEPTED  # the scan running is this command's
        if v.lidar.trigger(v.kin.position_m, v.kin.heading_deg, v.config.speedup) is None:
            return M.MAV_RESULT_TEMPORARILY_REJECTED, "LiDAR: a scan is running"
        return ACCEPTED
