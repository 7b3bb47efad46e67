"""Playing a telemetry log back to a MAVLink URL, at its own pace or faster.

What a vehicle sent (``gcs.tlog``: each packet after its timestamp) is written to the URL
at the moments it was seen, the gaps divided by ``speed``, so the TUI, QGroundControl or a
test watches a recorded flight as if it were live. Only the vehicle's side is played:
what the ground station sent in the session (system ``gcs_system_id``) is skipped, since
the watcher is the ground station now. pymavlink reads the log (its tlog reader is the
reference every ground station's logs are checked against).
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from pathlib import Path

from gcs.mavlink import GCS_SYSTEM_ID, mavutil
from planning.errors import InputError


@dataclass(frozen=True)
class ReplayReport:
    packets: int
    skipped: int  # the recorded ground station's own packets
    seconds: float  # wall time it took
    recorded_s: float  # the span of the log


def read_tlog(path: str | Path) -> list[tuple[float, bytes, int]]:
    """(time s, raw packet, source system) of every message in the log, in order."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: telemetry log not found")
    log = mavutil.mavlink_connection(str(path), notimestamps=False)
    out = []
    try:
        while (msg := log.recv_match()) is not None:
            if msg.get_type() == "BAD_DATA":
                continue
            out.append((float(msg._timestamp), bytes(msg.get_msgbuf()), msg.get_srcSystem()))
    finally:
        log.close()
    if not out:
        raise InputError(f"{path}: no MAVLink packets in the file (not a .tlog?)")
    return out


def replay(
    path: str | Path,
    url: str,
    speed: float = 1.0,
    stop: threading.Event | None = None,
    gcs_system_id: int = GCS_SYSTEM_ID,
) -> ReplayReport:
    """Play ``path`` to ``url``; returns when done or when ``stop`` is set."""
    if not speed > 0:
        raise InputError(f"replay speed must be above 0, got {speed}")
    records = read_tlog(path)
    from gcs.link import open_connection

    conn = open_connection(url, system_id=1, component_id=1)
    stop = stop or threading.Event()
    t_first, started = records[0][0], time.monotonic()
    sent = skipped = 0
    try:
        for t, packet, src in records:
            if src == gcs_system_id:
                skipped += 1
                continue
            if stop.wait(max((t - t_first) / speed - (time.monotonic() - started), 0.0)):
                break  # stopped while waiting for the packet's moment
            conn.write(packet)
            sent += 1
    finally:
        conn.close()
    return ReplayReport(sent, skipped, time.monotonic() - started, records[-1][0] - t_first)


class ReplaySession:
    """A recorded flight as a vehicle to watch (``vantage tui --replay``): the log played to
    a local port in a thread, a ``Vehicle`` listening there. Commands reach nobody."""

    def __init__(self, path: str | Path, speed: float = 1.0) -> None:
        from gcs.link import Link
        from gcs.mock_links import free_udp_port
        from gcs.vehicle import Vehicle

        read_tlog(path)  # a bad file is one clear error before anything starts
        port = free_udp_port()
        link = Link.open(f"udpin:127.0.0.1:{port}", heartbeat_hz=0)
        self._stop = threading.Event()
        self.report: ReplayReport | None = None

        def play() -> None:
            self.report = replay(path, f"udpout:127.0.0.1:{port}", speed, self._stop)

        self._thread = threading.Thread(target=play, name="replay", daemon=True)
        self._thread.start()
        try:
            self.vehicle = Vehicle(link, link.wait_vehicle(10.0), None, owns_link=True)
        except BaseException:
            self._stop.set()
            self._thread.join(timeout=2.0)
            link.close()
            raise

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self.vehicle.close()
