"""Telemetry on a fresh link to ArduCopter SITL, whose SERIAL0 streams only HEARTBEAT until
asked: a lost REQUEST_DATA_STREAM is sent again until the streams flow."""

from __future__ import annotations

import math
import threading
import time

from gcs.mavlink import mavlink
from gcs.mock_links import FaultModel, UdpRelay, message_id
from gcs.vehicle import Vehicle


class LoseTheFirstStreamRequests:
    def __init__(self, n: int) -> None:
        self.left, self._lock = n, threading.Lock()

    def __call__(self, packet: bytes) -> bool:
        if message_id(packet) != mavlink.MAVLINK_MSG_ID_REQUEST_DATA_STREAM:
            return False
        with self._lock:
            self.left -= 1
            return self.left >= 0


def test_streams_flow_although_the_first_two_requests_were_lost(fresh_sitl_copter):
    port = int(fresh_sitl_copter.url.rsplit(":", 1)[1])
    lose = LoseTheFirstStreamRequests(2)
    with (
        UdpRelay(("127.0.0.1", port), FaultModel(drop_if=lose), FaultModel(), back_sends=True) as relay,
        Vehicle.connect(f"udpout:127.0.0.1:{relay.front_port}", wait_s=15.0, tlog_path=None) as v,
    ):
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and not math.isfinite(v.state.lat_deg):
            time.sleep(0.1)
        assert math.isfinite(v.state.lat_deg) and math.isfinite(v.state.yaw_deg)
    assert lose.left < 0  # both were dropped, and a third got through
