"""How a mission points the gimbal and triggers the camera: the MAVLink commands each
autopilot release takes (``gcs.firmware_support`` picks the newest one a vehicle takes).
Apart from ``missions.builders`` so a form can list them without importing the planner."""

from __future__ import annotations

import enum


class GimbalProtocol(enum.StrEnum):
    V2 = "v2"  # DO_GIMBAL_MANAGER_PITCHYAW: PX4, ArduPilot 4.3 and later
    V1 = "v1"  # DO_MOUNT_CONTROL: ArduCopter, ArduPlane 4.1 and later
    ROI = "roi"  # DO_SET_ROI at the photo's target point: every ArduPilot, ArduPlane 4.0 too


class CameraProtocol(enum.StrEnum):
    V2 = "v2"  # IMAGE_START_CAPTURE: PX4, ArduPilot 4.4 and later
    V1 = "v1"  # DO_DIGICAM_CONTROL: every ArduPilot
