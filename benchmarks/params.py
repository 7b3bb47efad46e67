"""Full parameter download from ArduCopter 4.0.7 SITL (about 1,200 parameters) through a
lossy relay (10 ms one way), Vantage beside MAVProxy's own fetch and MAVSDK's param
client: success and seconds, per loss level, a fresh SITL for every level.

Run: .venv/bin/python benchmarks/params.py [--losses 0 0.1 0.2 0.3] [--seeds 2]
     [--clients vantage mavproxy mavsdk] [--timeout-s 120]

Each client is timed on the download alone, after it found the vehicle: Vantage from
``fetch_all`` to its return, MAVSDK from ``get_all_params`` to its return, MAVProxy
(a separate program, GPL, never imported) from its "Detected vehicle" line to its
"Received N parameters" line. MAVProxy fetches the list by itself on connecting.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.link import Link
from gcs.mock_links import FaultModel, UdpRelay
from gcs.params import ParamClient

TIMEOUT_S = 120.0


def vantage(port: int) -> tuple[int, float]:
    with Link.open(f"udpout:127.0.0.1:{port}") as link:
        client = ParamClient(link, link.wait_vehicle(20.0), stall_timeout_s=TIMEOUT_S)
        t = time.perf_counter()
        params = client.fetch_all()
        return len(params), time.perf_counter() - t


def mavsdk_client(port: int) -> tuple[int, float]:
    from mavsdk import ComponentType, Configuration, Mavsdk
    from mavsdk.plugins.param import Param

    m = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    try:
        m.add_any_connection(f"udpout://127.0.0.1:{port}")
        system = m.first_autopilot(20.0)
        if system is None:
            raise RuntimeError("MAVSDK found no autopilot")
        t = time.perf_counter()
        params = Param(system).get_all_params()
        took = time.perf_counter() - t
        n = len(params.int_params) + len(params.float_params) + len(getattr(params, "custom_params", []))
        return n, took
    finally:
        m.destroy()


def mavproxy_client(port: int) -> tuple[int, float]:
    import re

    from benchmarks.peers import MavproxyShell

    shell = MavproxyShell(f"udpout:127.0.0.1:{port}")
    try:
        if shell.wait_for("Detected vehicle", 30) is None:
            raise TimeoutError("MAVProxy saw no vehicle in 30 s")
        t = time.perf_counter()
        line = shell.wait_for("Received ", TIMEOUT_S)
        if line is None:
            raise TimeoutError(f"MAVProxy received no full list in {TIMEOUT_S:.0f} s")
        return int(re.search(r"Received (\d+) parameters", line)[1]), time.perf_counter() - t
    finally:
        shell.close()


CLIENTS = {"vantage": vantage, "mavproxy": mavproxy_client, "mavsdk": mavsdk_client}


def main() -> None:
    global TIMEOUT_S
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--losses", type=float, nargs="+", default=[0.0, 0.1, 0.2, 0.3])
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--clients", nargs="+", default=list(CLIENTS), choices=list(CLIENTS))
    ap.add_argument("--timeout-s", type=float, default=TIMEOUT_S)
    args = ap.parse_args()
    TIMEOUT_S = args.timeout_s
    from gcs.sitl import Sitl

    print(f"{'loss':>5} {'client':<9} {'ok':>4} {'s (median)':>10} {'params':>7}")
    for loss in args.losses:
        sitl = Sitl.start("copter")
        try:
            sitl.wait_ready()
            port = int(sitl.url.rsplit(":", 1)[1])
            for name in args.clients:
                times, counts, notes = [], [], []
                for seed in range(args.seeds):
                    faults = FaultModel(drop=loss, delay_s=0.01, seed=seed)
                    try:
                        with UdpRelay(("127.0.0.1", port), faults, faults, back_sends=True) as relay:
                            n, took = CLIENTS[name](relay.front_port)
                        counts.append(n)
                        times.append(took)
                    except Exception as exc:  # a failed client is a row, not a crash
                        notes.append(f"{type(exc).__name__}: {str(exc)[:80]}")
                full = max(counts, default=0)
                ok = sum(1 for c in counts if c == full and c > 0)
                t = float(np.median(times)) if times else float("nan")
                print(
                    f"{loss:5.0%} {name:<9} {ok}/{args.seeds} {t:10.1f} {full:7d}  {'; '.join(notes)}",
                    flush=True,
                )
        finally:
            sitl.stop()


if __name__ == "__main__":
    main()
