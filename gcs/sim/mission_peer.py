"""A minimal vehicle for protocol tests: HEARTBEAT plus the mission protocol, on a thread.

The full simulator (``gcs.sim.vehicle``) adds flight, commands, telemetry and FTP; this
peer is the mission protocol alone, so transfer tests measure the protocol, not a model.
"""

from __future__ import annotations

import threading
import time

from gcs.conventions import Autopilot
from gcs.mavlink import mavlink
from gcs.sim.components import send_autopilot_version
from gcs.sim.mission_server import MissionStore


class MissionPeer:
    def __init__(
        self,
        conn,
        conventions: Autopilot = Autopilot.PX4,
        heartbeat_hz: float = 1.0,
        firmware_version: tuple[int, int, int] | None = (4, 5, 7),
    ) -> None:
        self.conn = conn
        self.firmware_version = firmware_version
        self.store = MissionStore(conn, conventions)
        self._autopilot = Autopilot(conventions).heartbeat_id
        self._period = 1.0 / heartbeat_hz
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="mission-peer", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        next_hb = 0.0
        while not self._stop.is_set():
            now = time.monotonic()
            if now >= next_hb:
                self.conn.mav.heartbeat_send(
                    mavlink.MAV_TYPE_QUADROTOR, self._autopilot, 0, 0, mavlink.MAV_STATE_STANDBY
                )
                next_hb = now + self._period
            msg = self.conn.recv_msg()
            if msg is None:
                self.store.tick()
                self.conn.select(0.01)
                continue
            if (
                msg.get_type() == "COMMAND_LONG"
                and msg.command == mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES
                and self.firmware_version is not None
            ):
                send_autopilot_version(self.conn.mav, self.firmware_version)
                continue
            self.store.handle(msg)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)

    def __enter__(self) -> MissionPeer:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
