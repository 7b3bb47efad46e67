"""Mission commands a firmware release does not take, named before an upload.

An ArduPilot that does not know a command answers MAV_MISSION_UNSUPPORTED at that item
and drops the whole upload, which an operator learns only at the end, item by item. So
the flight plan is checked first against the autopilot's version (AUTOPILOT_VERSION,
asked for with MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES) and every item it cannot take is
named with the option that writes one it can. The table holds what was seen on ArduPlane
4.0.7 SITL (both refused) and the releases ArduPilot's developer docs give for them:
the gimbal manager commands from 4.3 ("Control a Gimbal / Camera Mount"),
IMAGE_START_CAPTURE from 4.4.0 ("Control a Camera").
"""

from __future__ import annotations

from dataclasses import dataclass

from gcs.conventions import Autopilot
from gcs.link import Link, VehicleInfo
from gcs.mavlink import mavlink
from missions.items import Mission

Version = tuple[int, int, int]


@dataclass(frozen=True)
class Requirement:
    since: Version
    instead: str  # the option that writes an item older releases take
    planes_only: bool = False


# taken on upload, but ArduPlane 4.0.7 SITL stops ("Mission command with ID 205 has no
# string") when its mission reaches one, with or without a mount configured; before this
# release a plane's only camera pointing is DO_SET_ROI
PLANE_MOUNT_SINCE: Version = (4, 1, 0)
ROI_INSTEAD = "--gimbal roi (DO_SET_ROI)"
GIMBAL_COMMANDS = {mavlink.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW, mavlink.MAV_CMD_DO_MOUNT_CONTROL}
ARDUPILOT_REQUIRES = {
    mavlink.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW: Requirement((4, 3, 0), "--gimbal v1 (DO_MOUNT_CONTROL)"),
    mavlink.MAV_CMD_IMAGE_START_CAPTURE: Requirement((4, 4, 0), "--camera v1 (DO_DIGICAM_CONTROL)"),
    mavlink.MAV_CMD_DO_MOUNT_CONTROL: Requirement(PLANE_MOUNT_SINCE, ROI_INSTEAD, planes_only=True),
}


def refused_on_upload(version: Version, plane: bool) -> frozenset[int]:
    """The commands an ArduPilot of ``version`` answers MAV_MISSION_UNSUPPORTED (what the
    simulator refuses when it plays that release): the table's, but for the one a plane
    takes and then fails on, and ArduPlane 4.0's DO_SET_ROI_LOCATION (seen on SITL; when
    ArduPlane began to take it is not pinned down, ``PLANE_MOUNT_SINCE`` here)."""
    out = {c for c, r in ARDUPILOT_REQUIRES.items() if not r.planes_only and version < r.since}
    if plane and version < PLANE_MOUNT_SINCE:
        out.add(mavlink.MAV_CMD_DO_SET_ROI_LOCATION)
    return frozenset(out)


def mission_protocols(autopilot, version: Version | None, plane: bool) -> tuple[str, str]:
    """The gimbal and camera protocols (``missions.builders``' ``GimbalProtocol`` and
    ``CameraProtocol`` values) a mission for this firmware should use: the newest it takes
    by ``ARDUPILOT_REQUIRES``. PX4, and a release not known, get v2 (the upload's own
    check then names what to plan with instead)."""
    if Autopilot(autopilot) is not Autopilot.ARDUPILOT or version is None:
        return "v2", "v2"
    gimbal = "v2"
    if version < ARDUPILOT_REQUIRES[mavlink.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW].since:
        gimbal = "roi" if plane and version < PLANE_MOUNT_SINCE else "v1"
    camera = "v2" if version >= ARDUPILOT_REQUIRES[mavlink.MAV_CMD_IMAGE_START_CAPTURE].since else "v1"
    return gimbal, camera


def decode_version(flight_sw_version: int) -> Version:
    """AUTOPILOT_VERSION.flight_sw_version: major, minor, patch in its top three bytes."""
    v = int(flight_sw_version)
    return ((v >> 24) & 0xFF, (v >> 16) & 0xFF, (v >> 8) & 0xFF)


def firmware_version(link: Link, target: VehicleInfo, wait_s: float = 1.5) -> Version | None:
    """The autopilot's release, or None if it does not say within ``wait_s``."""
    msg = link.ask(
        target,
        mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,
        "AUTOPILOT_VERSION",
        wait_s,
        (1,),
        accept=lambda m: m.flight_sw_version != 0,
    )
    return None if msg is None else decode_version(msg.flight_sw_version)


def unsupported_items(
    mission: Mission, autopilot: Autopilot | str, version: Version | None, plane: bool = False
) -> list[str]:
    """What the firmware would refuse or fail on, one line per kind of item (empty: all
    taken). ``plane``: the vehicle is a fixed wing (ArduPlane)."""
    if Autopilot(autopilot) is not Autopilot.ARDUPILOT or version is None:
        return []
    out = []
    for command, req in ARDUPILOT_REQUIRES.items():
        seqs = [k for k, item in enumerate(mission.items) if item.command == command]
        if not seqs or version >= req.since or (req.planes_only and not plane):
            continue
        old_plane = plane and version < PLANE_MOUNT_SINCE
        instead = ROI_INSTEAD if old_plane and command in GIMBAL_COMMANDS else req.instead
        name = mission.items[seqs[0]].name
        since = ".".join(map(str, req.since))
        who = "ArduPlane" if req.planes_only else "ArduPilot"
        out.append(
            f"{len(seqs)} {name} item(s) (first: item {seqs[0]}) need {who} {since}, "
            f"the vehicle runs {'.'.join(map(str, version))}: plan with {instead}"
        )
    return out
