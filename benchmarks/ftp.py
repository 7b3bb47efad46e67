"""MAVLink FTP download throughput: Vantage's client beside MAVSDK's own Ftp client, on the
same server (MAVSDK's FtpServer) through the same lossy relay (10 ms one way).

Run: .venv/bin/python benchmarks/ftp.py [--sizes-mb 1 10] [--losses 0 0.05 0.1] [--seeds 1]

Figures from the issue, measured for MAVSDK 4.1's client against its FtpServer through
a relay with 10 ms one-way delay: 1 MB in 9.7 s with burst reads and no loss, 40 s at
10 % loss, over 60 s without burst. Goal: at 10 % loss well under 30 s, ahead of both
clients. pymavlink's mavftp is not run: it is GPL-3.0-or-later (Vantage does not import
it), and against this server it misses the end of a burst and times out.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.ftp import FtpClient
from gcs.link import Link
from gcs.mock_links import FaultModel, UdpRelay
from tests.mavsdk_peers import MavsdkVehicle

TIMEOUT_S = 180.0


def vantage(port, remote, out_dir, burst: bool):
    with Link.open(f"udpout:127.0.0.1:{port}") as link:
        link.wait_vehicle(10)
        return FtpClient(link, burst=burst).download(remote, out_dir)


def mavsdk_client(port, remote, out_dir, burst: bool):
    from mavsdk import ComponentType, Configuration, Mavsdk
    from mavsdk.plugins.ftp import Ftp

    m = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    try:
        m.add_any_connection(f"udpout://127.0.0.1:{port}")
        system = m.first_autopilot(10.0)
        if system is None:
            raise RuntimeError("MAVSDK found no autopilot")
        ftp = Ftp(system)
        done, result = threading.Event(), []

        def cb(res, _progress, _ud):
            if int(res) != 2:  # NEXT is progress; anything else ends the transfer
                result.append(int(res))
                done.set()

        ftp.download_async(remote, str(out_dir), burst, cb)
        if not done.wait(TIMEOUT_S):
            raise TimeoutError(f"no result in {TIMEOUT_S:.0f} s")
        if result[-1] != 1:  # SUCCESS
            raise RuntimeError(f"MAVSDK ftp result {result[-1]}")
        return Path(out_dir) / Path(remote).name
    finally:
        m.destroy()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sizes-mb", type=float, nargs="+", default=[1, 10])
    ap.add_argument("--losses", type=float, nargs="+", default=[0.0, 0.05, 0.10])
    ap.add_argument("--seeds", type=int, default=1)
    args = ap.parse_args()
    from mavsdk.plugins.ftp_server import FtpServer

    print(f"{'size':>6} {'loss':>5} {'client':<22} {'s (median)':>10} {'MB/s':>6} {'ok':>4}")
    for mb in args.sizes_mb:
        data = np.random.default_rng(0).bytes(int(mb * 1_000_000))
        root = Path(tempfile.mkdtemp())
        (root / "scan.bin").write_bytes(data)
        for loss in args.losses:
            for name, fn, burst in (
                ("vantage (burst)", vantage, True),
                ("vantage (windowed reads)", vantage, False),
                ("mavsdk Ftp (burst)", mavsdk_client, True),
            ):
                times, ok = [], 0
                for seed in range(args.seeds):
                    vehicle = MavsdkVehicle()
                    server = FtpServer(vehicle.mavsdk.server_component())
                    server.set_root_dir(str(root))
                    relay = UdpRelay(
                        ("127.0.0.1", vehicle.port), FaultModel(drop=loss, delay_s=0.01, seed=seed)
                    )
                    try:
                        with relay:
                            out = Path(tempfile.mkdtemp())
                            t = time.perf_counter()
                            got = fn(relay.front_port, "/scan.bin", out, burst)
                            times.append(time.perf_counter() - t)
                            ok += Path(got).read_bytes() == data
                    except Exception as exc:  # a failed or timed-out client is a row, not a crash
                        print(f"  {name}: {type(exc).__name__}: {exc}")
                    finally:
                        vehicle.close()
                t = float(np.median(times)) if times else float("nan")
                print(f"{mb:5.0f}M {loss:5.0%} {name:<22} {t:10.1f} {mb / t:6.2f} {ok}/{args.seeds}")


if __name__ == "__main__":
    main()
