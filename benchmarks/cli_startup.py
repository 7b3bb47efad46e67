"""How fast ``vantage`` starts, beside MAVProxy's ``mavproxy.py --help`` in the same run.

    .venv/bin/python benchmarks/cli_startup.py [--runs 5]

Each round runs every case once, in turn (interleaved: this machine's speed moves from day
to day, so only figures from one run compare). Wall seconds from ``Popen`` to the exit,
or, for ``mission upload``, to the first datagram a listening socket receives from it
(the vehicle's side hears the GCS). The goals (issue 35): ``--help`` under 0.3 s,
``mission show`` under 0.5 s, the upload's first packet within 1 s. MAVProxy is
installed into its own virtualenv on first use (``benchmarks/peers.py``) and never imported.
"""

from __future__ import annotations

import argparse
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.peers import mavproxy_program

VANTAGE = str(Path(sys.executable).with_name("vantage"))
GOALS_S = {
    "vantage --help": 0.3,
    "vantage mission show FILE": 0.5,
    "vantage mission upload: first packet": 1.0,
}


def timed_exit(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t0


def first_packet(plan: Path) -> float:
    """Seconds from starting ``vantage mission upload`` to its first datagram arriving."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as listener:
        listener.bind(("127.0.0.1", 0))
        listener.settimeout(10)
        port = listener.getsockname()[1]
        cmd = [VANTAGE, "mission", "upload", str(plan), "--connect", f"udpout:127.0.0.1:{port}", "--no-tlog"]
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            listener.recvfrom(65535)
            return time.perf_counter() - t0
        finally:
            proc.kill()
            proc.wait()


def mission_file(folder: Path) -> Path:
    from missions.formats import write_mission_file
    from missions.items import Mission, takeoff, waypoint

    legs = (waypoint(1.2841 + i * 1e-4, 103.8515, 30.0) for i in range(29))
    items = (takeoff(1.2841, 103.8515, 20.0), *legs)
    path = folder / "bench.plan"
    write_mission_file(path, {"mission": Mission(items, home=(1.2841, 103.8515, 12.0))})
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    mavproxy = str(mavproxy_program())
    with tempfile.TemporaryDirectory() as tmp:
        plan = mission_file(Path(tmp))
        cases = {
            "vantage --help": lambda: timed_exit([VANTAGE, "--help"]),
            "vantage mission show FILE": lambda: timed_exit([VANTAGE, "mission", "show", str(plan)]),
            "vantage mission upload: first packet": lambda: first_packet(plan),
            "mavproxy.py --help (MAVProxy)": lambda: timed_exit([mavproxy, "--help"]),
        }
        times: dict[str, list[float]] = {name: [] for name in cases}
        for _ in range(args.runs):
            for name, run in cases.items():
                times[name].append(run())
    print(f"| case ({args.runs} interleaved runs) | median s | best s | goal s |")
    print("| --- | --- | --- | --- |")
    for name, ts in times.items():
        goal = GOALS_S.get(name)
        print(f"| {name} | {statistics.median(ts):.3f} | {min(ts):.3f} | {goal if goal else '-'} |")


if __name__ == "__main__":
    main()
