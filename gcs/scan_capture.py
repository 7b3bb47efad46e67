"""A LiDAR scan (or any capture whose file is fetched by MAVLink FTP) from a payload
component, as the camera protocol runs it: trigger, wait for CAMERA_IMAGE_CAPTURED (asked
for again by index if it is lost), download the file and its sidecar. The client beside
``gcs.commands`` and ``gcs.ftp`` that it drives, peer of the simulator's and the payload
node's capture servers."""

from __future__ import annotations

import contextlib
import json
import time
from dataclasses import dataclass
from pathlib import Path

from gcs.commands import CommandClient, CommandError
from gcs.ftp import FtpClient, parse_mftp_url
from gcs.link import Link
from gcs.mavlink import LIDAR_COMPONENT, mavlink
from planning.errors import ExitCode, VantageError


class CaptureTimeout(VantageError):
    exit_code = ExitCode.TIMEOUT


@dataclass(frozen=True)
class ScanFiles:
    """A downloaded LiDAR scan: the cloud, and the sidecar saying where the sensor was."""

    cloud: Path
    meta: dict
    url: str
    index: int


class ScanCapture:
    def __init__(self, link: Link, system_id: int, commands: CommandClient, ftp: FtpClient) -> None:
        self.link, self.system_id, self.commands, self.ftp = link, system_id, commands, ftp

    def capture(
        self,
        local_dir: str | Path,
        timeout_s: float = 60.0,
        component: int = LIDAR_COMPONENT,
        progress=None,
        rerequest_s: float = 3.0,
        watch=None,
    ) -> ScanFiles:
        """Trigger a LiDAR scan, wait for its CAMERA_IMAGE_CAPTURED, download it and its sidecar.

        The scan's index is learnt first (CAMERA_CAPTURE_STATUS.image_count); if the
        announcement does not come, it is asked for again by that index every
        ``rerequest_s`` (REQUEST_MESSAGE), as the camera protocol allows, so one lost
        message costs seconds, not the scan. ``watch``, if given, is called at least every
        0.2 s while waiting and with each part of the download, and may raise to end it (a
        procedure's crash watch).
        """
        sub = self.link.subscribe({"CAMERA_IMAGE_CAPTURED", "CAMERA_CAPTURE_STATUS"})
        try:
            index = self._next_index(sub, component)
            self.commands.image_start_capture(component)
            started = time.monotonic()
            deadline, next_ask, asks = started + timeout_s, started + rerequest_s, 0
            while True:
                now = time.monotonic()
                if now >= deadline:
                    asked = (
                        f"image {index}, asked again {asks} times" if index is not None else "index unknown"
                    )
                    raise CaptureTimeout(
                        f"no scan announced by component {component} within {timeout_s:g} s ({asked})"
                    )
                if index is not None and now >= next_ask:
                    next_ask = now + rerequest_s
                    asks += 1
                    with contextlib.suppress(CommandError):
                        self.commands.long(
                            mavlink.MAV_CMD_REQUEST_MESSAGE,
                            float(mavlink.MAVLINK_MSG_ID_CAMERA_IMAGE_CAPTURED),
                            float(index),
                            component=component,
                        )
                if watch is not None:
                    watch()
                msg = sub.get(min(deadline, next_ask, time.monotonic() + 0.2) - time.monotonic())
                if msg is None or msg.get_type() != "CAMERA_IMAGE_CAPTURED":
                    continue
                if msg.get_srcSystem() != self.system_id or msg.get_srcComponent() != component:
                    continue
                if index is not None and msg.image_index != index:
                    continue
                if msg.capture_result != 1:
                    raise CommandError(f"component {component} reports the scan failed")
                url = msg.file_url.rstrip("\0") if isinstance(msg.file_url, str) else msg.file_url.decode()
                break
        finally:
            self.link.unsubscribe(sub)
        comp, remote = parse_mftp_url(url)
        ftp = self.ftp if comp in (None, self.ftp.compid) else FtpClient(self.link, self.system_id, comp)

        def watched_progress(done: int, total: int) -> None:  # the download is watched too
            if watch is not None:
                watch()
            if progress is not None:
                progress(done, total)

        cloud = ftp.download(remote, local_dir, progress=watched_progress)
        meta_path = ftp.download(remote.rsplit(".", 1)[0] + ".json", local_dir, progress=watched_progress)
        return ScanFiles(cloud, json.loads(meta_path.read_text()), url, int(msg.image_index))

    def _next_index(self, sub, component: int) -> int | None:
        """The index the next capture will have, or None if the component does not say."""
        for _ in range(3):
            try:
                self.commands.long(
                    mavlink.MAV_CMD_REQUEST_MESSAGE,
                    float(mavlink.MAVLINK_MSG_ID_CAMERA_CAPTURE_STATUS),
                    component=component,
                )
            except CommandError:
                return None
            deadline = time.monotonic() + 1.0
            while (left := deadline - time.monotonic()) > 0:
                msg = sub.get(left)
                if (
                    msg is not None
                    and msg.get_type() == "CAMERA_CAPTURE_STATUS"
                    and msg.get_srcSystem() == self.system_id
                    and msg.get_srcComponent() == component
                ):
                    return int(msg.image_count)
        return None
