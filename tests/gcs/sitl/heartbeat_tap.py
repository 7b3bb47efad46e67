"""A lossy hop in front of SITL, in a process of its own, that times the GCS heartbeats
as they arrive: the TUI's process and its GIL cannot delay the timing. It prints the port
a GCS connects to (``udpout:127.0.0.1:PORT``), then reads commands on stdin: ``cut``
makes the hop drop everything; end of input prints the arrival times as JSON and exits.

    python -m tests.gcs.sitl.heartbeat_tap SITL_UDP_PORT
"""

from __future__ import annotations

import json
import sys
import threading
import time

from gcs.mavlink import mavlink
from gcs.mock_links import FaultModel, UdpRelay

GCS_SYSTEM_ID = 255


def main() -> None:
    times: list[float] = []
    lock = threading.Lock()
    parser = mavlink.MAVLink(None)
    parser.robust_parsing = True

    def tap(data: bytes) -> None:
        now = time.monotonic()
        for msg in parser.parse_buffer(data) or []:
            if msg.get_type() == "HEARTBEAT" and msg.get_srcSystem() == GCS_SYSTEM_ID:
                with lock:
                    times.append(now)

    with UdpRelay(("127.0.0.1", int(sys.argv[1])), FaultModel(), back_sends=True, tap=tap) as relay:
        print(relay.front_port, flush=True)
        for line in sys.stdin:
            if line.strip() == "cut":
                relay.set_faults(FaultModel(drop=1.0))
                print(time.monotonic(), flush=True)
    with lock:
        print(json.dumps(times), flush=True)


if __name__ == "__main__":
    main()
