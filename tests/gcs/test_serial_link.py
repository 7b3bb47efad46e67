"""A serial telemetry radio as the link (``--connect /dev/ttyUSB0,57600``), played by a
pseudo-terminal pair: Vantage opens the terminal end by its path and baud rate, as it
would a radio, and the mission protocol's vehicle runs on the other end."""

from __future__ import annotations

import os
import select
import tty

from gcs.link import Link, open_connection
from gcs.mavlink import mavutil
from gcs.mission_transfer import MissionClient
from gcs.sim.mission_peer import MissionPeer
from tests.gcs.test_mission_transfer import flight_plan


class PtyMaster(mavutil.mavfile):
    """The vehicle's end: pymavlink over the pseudo-terminal's controlling side."""

    def __init__(self, fd: int) -> None:
        super().__init__(fd, "pty-master", source_system=1, source_component=1)

    def recv(self, n=None):
        ready, _, _ = select.select([self.fd], [], [], 0)
        return os.read(self.fd, n or 1024) if ready else b""

    def write(self, buf):
        os.write(self.fd, buf)

    def select(self, timeout):
        select.select([self.fd], [], [], timeout)


def test_mission_upload_over_a_serial_device():
    master, slave = os.openpty()
    tty.setraw(slave)
    path = os.ttyname(slave)
    peer = MissionPeer(PtyMaster(master), "ardupilot")
    try:
        with Link(open_connection(f"{path},57600"), name=path) as link:
            client = MissionClient(link, link.wait_vehicle(10.0))
            result = client.upload(flight_plan(20))
            assert result.verified and len(peer.store.missions[0]) == 21  # home at seq 0
    finally:
        peer.stop()
        os.close(slave)
        os.close(master)
