"""The camera protocol's memory of a capturing component (the LiDAR, the camera).

Each CAMERA_IMAGE_CAPTURED it announced is kept by image index, so a GCS that lost one
on the link can ask for it again (REQUEST_MESSAGE, as the camera protocol allows), and
CAMERA_CAPTURE_STATUS gives the count a GCS learns the next index from. The built-in
simulator and the payload that rides along SITL (``gcs.payload``) answer through this one
class, so a GCS cannot tell them apart.
"""

from __future__ import annotations

import time

from gcs.mavlink import mavlink
from gcs.sim.payload import euler_quaternion

M = mavlink


class Captures:
    def __init__(self) -> None:
        self._sent: dict[int, object] = {}  # image index -> its CAMERA_IMAGE_CAPTURED

    def status(self, encoder, boot_ms: int, count: int):
        """CAMERA_CAPTURE_STATUS: idle, ``count`` images so far."""
        return encoder.camera_capture_status_encode(boot_ms, 0, 0, 0.0, 0, float("nan"), count)

    def captured(
        self,
        encoder,
        boot_ms: int,
        index: int,
        url: str,
        ok: bool,
        global_m: tuple[float, float, float],
        relative_alt_m: float,
        attitude_deg: tuple[float, float, float],
    ):
        """CAMERA_IMAGE_CAPTURED for image ``index`` (kept for a GCS that asks again);
        ``global_m`` is (lat, lon, alt AMSL) as the vehicle believes it."""
        lat, lon, alt = global_m
        msg = encoder.camera_image_captured_encode(
            boot_ms,
            int(time.time() * 1e6),
            0,
            round(lat * 1e7),
            round(lon * 1e7),
            round(alt * 1000),
            round(relative_alt_m * 1000),
            euler_quaternion(*attitude_deg),
            index,
            1 if ok else 0,
            url.encode()[:205],
        )
        self._sent[index] = msg
        return msg

    def again(self, index: int):
        """The announcement of image ``index``, or None if there was none."""
        return self._sent.get(index)

    def answer_request(self, encoder, boot_ms: int, count: int, msg_id: int, index: int):
        """What REQUEST_MESSAGE for ``msg_id`` (param 2: the image index) is answered with,
        or None (then the request is denied)."""
        if msg_id == M.MAVLINK_MSG_ID_CAMERA_CAPTURE_STATUS:
            return self.status(encoder, boot_ms, count)
        if msg_id == M.MAVLINK_MSG_ID_CAMERA_IMAGE_CAPTURED:
            return self.again(index)
        return None
