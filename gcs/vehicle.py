"""One vehicle as the procedures and the terminal UI see it: a ``Vehicle`` over a shared
link, with its telemetry, commands, mission transfer and file transfer.

The facade owns nothing it cannot close: ``Vehicle.connect`` opens the link (signed when
a key is given), waits for the vehicle's heartbeat, and ``close`` stops the telemetry and
the link. The protocol clients stay reachable (``vehicle.commands``, ``vehicle.missions``,
``vehicle.ftp``) for what the shortcuts here do not cover.
"""

from __future__ import annotations

from pathlib import Path

from gcs.commands import CommandAck, CommandClient
from gcs.ftp import FtpClient
from gcs.link import Link, VehicleInfo
from gcs.mission_transfer import MissionClient
from gcs.telemetry import Telemetry, VehicleState
from missions.items import Mission


class Vehicle:
    def __init__(
        self, link: Link, info: VehicleInfo, autopilot: str | None = None, owns_link: bool = False
    ) -> None:
        self.link, self.info, self._owns_link = link, info, owns_link
        self.telemetry = Telemetry(link, info.system_id)
        self.commands = CommandClient(link, info.system_id, info.component_id)
        self.missions = MissionClient(link, info, autopilot)
        self.ftp = FtpClient(link, info.system_id, info.component_id)

    @classmethod
    def connect(
        cls,
        url: str,
        signing_key: bytes | None = None,
        wait_s: float = 10.0,
        system_id: int | None = None,
        autopilot: str | None = None,
    ) -> Vehicle:
        link = Link.open(url, signing_key=signing_key)
        try:
            info = link.wait_vehicle(wait_s, system_id)
        except BaseException:
            link.close()
            raise
        return cls(link, info, autopilot, owns_link=True)

    def close(self) -> None:
        self.telemetry.close()
        if self._owns_link:
            self.link.close()

    def __enter__(self) -> Vehicle:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def state(self) -> VehicleState:
        return self.telemetry.snapshot()

    def arm(self, force: bool = False) -> CommandAck:
        return self.commands.arm(force)

    def disarm(self, force: bool = False) -> CommandAck:
        return self.commands.disarm(force)

    def takeoff(self, altitude_m: float) -> CommandAck:
        return self.commands.takeoff(altitude_m)

    def land(self) -> CommandAck:
        return self.commands.land()

    def upload(self, mission: Mission, progress=None):
        return self.missions.upload(mission, progress=progress)

    def download_file(self, remote: str, local_dir: str | Path, progress=None) -> Path:
        return self.ftp.download(remote, local_dir, progress=progress)
