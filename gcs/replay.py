"""Playing a telemetry log back to a MAVLink URL, at its own pace or faster.

What a vehicle sent (``gcs.tlog``: each packet after its timestamp) is written to the URL
at the moments it was seen, the gaps divided by ``speed``, so the TUI, QGroundControl or a
test watches a recorded flight as if it were live. Only the vehicles' side is played:
every ground station's traffic is skipped, since the watcher is the ground station now. A
ground station is known by its heartbeat's type (MAV_TYPE_GCS), whatever its system id,
so another station's requests forwarded in the session are skipped too; the recording
GCS's own id (``gcs_system_id``) is skipped even where it sent no heartbeat. A silence
longer than ``max_gap_s`` (the time between two sessions, a GCS that was paused) is cut
to that. pymavlink reads the log (its tlog reader is the reference every ground
station's logs are checked against).
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from pathlib import Path

from gcs.mavlink import GCS_SYSTEM_ID, mavlink, mavutil
from gcs.urls import UrlRole, open_connection
from planning.errors import InputError


@dataclass(frozen=True)
class ReplayReport:
    packets: int
    skipped: int  # ground stations' packets
    seconds: float  # wall time it took
    recorded_s: float  # the span of the log
    gaps_cut: int = 0  # silences longer than max_gap_s, shortened


@dataclass(frozen=True)
class Record:
    t_s: float
    packet: bytes
    source: tuple[int, int]  # system, component
    gcs_heartbeat: bool  # a HEARTBEAT of type MAV_TYPE_GCS


def read_tlog(path: str | Path) -> list[Record]:
    """Every message in the log, in order."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: telemetry log not found")
    log = mavutil.mavlink_connection(str(path), notimestamps=False)
    out = []
    try:
        while (msg := log.recv_match()) is not None:
            kind = msg.get_type()
            if kind == "BAD_DATA":
                continue
            gcs = kind == "HEARTBEAT" and msg.type == mavlink.MAV_TYPE_GCS
            source = (msg.get_srcSystem(), msg.get_srcComponent())
            out.append(Record(float(msg._timestamp), bytes(msg.get_msgbuf()), source, gcs))
    finally:
        log.close()
    if not out:
        raise InputError(f"{path}: no MAVLink packets in the file (not a .tlog?)")
    return out


def ground_stations(records: list[Record]) -> set[tuple[int, int]]:
    """The (system, component) pairs that sent a GCS heartbeat anywhere in the log."""
    return {r.source for r in records if r.gcs_heartbeat}


def _is_ground_station(record: Record, stations: set[tuple[int, int]], gcs_system_id: int) -> bool:
    return record.source in stations or record.source[0] == gcs_system_id


def replay(
    path: str | Path,
    url: str,
    speed: float = 1.0,
    stop: threading.Event | None = None,
    gcs_system_id: int = GCS_SYSTEM_ID,
    max_gap_s: float | None = None,
) -> ReplayReport:
    """Play ``path`` to ``url`` (``udp:`` sends there, as MAVProxy's ``--out``); returns
    when done or when ``stop`` is set. ``max_gap_s``: no silence of the log is kept longer."""
    if not speed > 0:
        raise InputError(f"replay speed must be above 0, got {speed}")
    if max_gap_s is not None and not max_gap_s > 0:
        raise InputError(f"replay --max-gap-s must be above 0, got {max_gap_s}")
    records = read_tlog(path)
    stations = ground_stations(records)
    played = [r for r in records if not _is_ground_station(r, stations, gcs_system_id)]
    conn = open_connection(url, system_id=1, component_id=1, role=UrlRole.OUT)
    stop = stop or threading.Event()
    started = time.monotonic()
    sent = gaps_cut = 0
    at_s, last_t = 0.0, played[0].t_s if played else 0.0  # the log's time, silences cut
    try:
        for r in played:
            gap = r.t_s - last_t
            if max_gap_s is not None and gap > max_gap_s:
                gap, gaps_cut = max_gap_s, gaps_cut + 1
            at_s, last_t = at_s + max(gap, 0.0), r.t_s
            if stop.wait(max(at_s / speed - (time.monotonic() - started), 0.0)):
                break  # stopped while waiting for the packet's moment
            conn.write(r.packet)
            sent += 1
    finally:
        conn.close()
    span = records[-1].t_s - records[0].t_s
    return ReplayReport(sent, len(records) - len(played), time.monotonic() - started, span, gaps_cut)


class ReplaySession:
    """A recorded flight as a vehicle to watch (``vantage tui --replay``): the log played to
    a local port in a thread, a ``Vehicle`` listening there. Commands reach nobody."""

    def __init__(self, path: str | Path, speed: float = 1.0, max_gap_s: float | None = None) -> None:
        from gcs.link import Link
        from gcs.mock_links import free_udp_port
        from gcs.vehicle import Vehicle

        read_tlog(path)  # a bad file is one clear error before anything starts
        port = free_udp_port()
        link = Link.open(f"udpin:127.0.0.1:{port}", heartbeat_hz=0)
        self._stop = threading.Event()
        self.report: ReplayReport | None = None

        def play() -> None:
            self.report = replay(path, f"udpout:127.0.0.1:{port}", speed, self._stop, max_gap_s=max_gap_s)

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
