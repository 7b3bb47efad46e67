"""MAVLink FTP download throughput: Vantage's client beside MAVSDK's own Ftp client,
MAVProxy's ftp module and pymavlink's mavftp, on the same server through the same lossy
relay (10 ms one way). Three servers: ArduCopter 4.0.7 SITL (a fresh one for every run,
from ../shared/sitl or $VANTAGE_SITL_DIR), MAVSDK's FtpServer (an independent
implementation) and the simulator's (ArduPilot conventions: honours the burst size, ends
a burst with NAK end-of-file).

Run: .venv/bin/python benchmarks/ftp.py [--sizes-mb 1 10] [--losses 0 0.05 0.1] [--seeds 1]
     [--servers sitl mavsdk sim] [--clients vantage-burst vantage-reads mavsdk mavproxy mavftp]

Every client's time is that of the download alone, from the request to the last byte,
after the vehicle was found: MAVProxy's is what it prints itself ("Wrote N bytes ... in
T s", after its start-up and parameter download), mavftp's is the program's wall time
less its measured start-up.

Figures from the issue, measured for MAVSDK 4.1's client against its FtpServer through
a relay with 10 ms one-way delay: 1 MB in 9.7 s with burst reads and no loss, 40 s at
10 % loss, over 60 s without burst. Goal: at 10 % loss well under 30 s, ahead of both
clients. pymavlink's mavftp is GPL-3.0-or-later, so Vantage never imports it: this
benchmark runs it as a separate program (``python -m pymavlink.mavftp``), and its time
is the program's wall time less its measured start-up.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.ftp import FtpClient
from gcs.link import Link
from gcs.mock_links import FaultModel, UdpRelay, free_udp_port
from tests.mavsdk_peers import MavsdkVehicle

TIMEOUT_S = 180.0


def mavproxy_client(port, remote, out_dir, burst: bool, relay=None):
    """MAVProxy's ftp module, typed into its console; (file, the seconds it reports)."""
    import re

    from benchmarks.peers import MavproxyShell

    out = Path(out_dir) / Path(remote).name
    shell = MavproxyShell(f"udpout:127.0.0.1:{port}")
    try:
        shell.wait_for("Received", 120)  # its parameter download first, not sharing the link
        shell.send("module load ftp")
        time.sleep(1.0)
        shell.send(f"ftp get {remote} {out}")
        line = shell.wait_for("Wrote ", TIMEOUT_S)
        if line is None:
            raise TimeoutError(f"MAVProxy wrote nothing within {TIMEOUT_S:.0f} s")
        seconds = float(re.search(r" in ([0-9.]+)s", line)[1])
        return out, seconds
    finally:
        shell.close()


def vantage(port, remote, out_dir, burst: bool):
    with Link.open(f"udpout:127.0.0.1:{port}") as link:
        link.wait_vehicle(10)
        t = time.perf_counter()
        got = FtpClient(link, burst=burst).download(remote, out_dir)
        return got, time.perf_counter() - t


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
        t = time.perf_counter()

        def cb(res, _progress, _ud):
            if int(res) != 2:  # NEXT is progress; anything else ends the transfer
                result.append(int(res))
                done.set()

        ftp.download_async(remote, str(out_dir), burst, cb)
        if not done.wait(TIMEOUT_S):
            raise TimeoutError(f"no result in {TIMEOUT_S:.0f} s")
        took = time.perf_counter() - t
        if result[-1] != 1:  # SUCCESS
            raise RuntimeError(f"MAVSDK ftp result {result[-1]}")
        return Path(out_dir) / Path(remote).name, took
    finally:
        m.destroy()


def mavftp_client(port, remote, out_dir, burst: bool, relay=None):
    """pymavlink's mavftp as its own process, listening where the relay sends (it waits
    for a heartbeat before it speaks, so the relay is told its address beforehand)."""
    listen = free_udp_port()
    prime_vehicle(relay.front_port, listen)
    relay.client = ("127.0.0.1", listen)
    out = Path(out_dir) / Path(remote).name
    cmd = [
        sys.executable,
        "-m",
        "pymavlink.mavftp",
        "--device",
        f"udpin:127.0.0.1:{listen}",
        "--loglevel",
        "ERROR",
    ]
    env = dict(os.environ, MAVLINK20="1")
    proc = subprocess.run(
        [*cmd, "get", remote, str(out)], capture_output=True, text=True, timeout=TIMEOUT_S, env=env
    )
    if proc.returncode != 0 or not out.exists():
        raise RuntimeError(f"mavftp exit {proc.returncode}: {(proc.stderr or proc.stdout).strip()[-200:]}")
    return out


def prime_vehicle(front_port: int, from_port: int) -> None:
    """One GCS heartbeat from mavftp's future port, so that the vehicle (which answers only
    an address it has heard from) starts sending its heartbeats towards it."""
    import socket

    from gcs.mavlink import mavlink

    mav = mavlink.MAVLink(None, 250, 190)
    packet = mav.heartbeat_encode(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0).pack(mav)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", from_port))
        sock.sendto(packet, ("127.0.0.1", front_port))
    time.sleep(0.2)


def mavftp_startup_s() -> float:
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import pymavlink.mavftp"], check=True)
    return time.perf_counter() - t


class SitlServer:
    """A fresh ArduCopter SITL per run, the file in its working directory (SITL serves the
    host's file system from its root); it sends first, so the relay listens for it."""

    back_sends = True

    def __init__(self, root: Path) -> None:
        from gcs.sitl import Sitl

        self.sitl = Sitl.start("copter")
        try:
            self.sitl.wait_ready()
            (self.sitl.workdir / "scan.bin").write_bytes((root / "scan.bin").read_bytes())
        except BaseException:
            self.sitl.stop()
            raise
        self.remote = str(self.sitl.workdir / "scan.bin")
        self.port = int(self.sitl.url.rsplit(":", 1)[1])

    def close(self) -> None:
        self.sitl.stop()


class MavsdkServer:
    back_sends = False
    remote = "/scan.bin"

    def __init__(self, root: Path) -> None:
        from mavsdk.plugins.ftp_server import FtpServer

        self.vehicle = MavsdkVehicle()
        self.server = FtpServer(self.vehicle.mavsdk.server_component())
        self.server.set_root_dir(str(root))
        self.port = self.vehicle.port

    def close(self) -> None:
        self.vehicle.close()


class SimServer:
    """The simulator's FTP server (ArduPilot conventions), listening on UDP."""

    back_sends = False
    remote = "/scan.bin"

    def __init__(self, root: Path) -> None:
        from gcs.link import open_connection
        from gcs.sim.config import SimConfig
        from gcs.sim.vehicle import SimVehicle

        self.port = free_udp_port()
        conn = open_connection(f"udpin:127.0.0.1:{self.port}", system_id=1, component_id=1)
        self.sim = SimVehicle(conn, None, SimConfig(files_dir=root, ftp_bytes_per_s=1_000_000)).start()

    def close(self) -> None:
        self.sim.stop()


SERVERS = {"sitl": SitlServer, "mavsdk": MavsdkServer, "sim": SimServer}
CLIENTS = {
    "vantage-burst": ("vantage (burst)", vantage, True),
    "vantage-reads": ("vantage (windowed reads)", vantage, False),
    "mavsdk": ("mavsdk Ftp (burst)", mavsdk_client, True),
    "mavproxy": ("MAVProxy ftp (burst)", mavproxy_client, True),
    "mavftp": ("pymavlink mavftp (burst)", mavftp_client, True),
}


def main() -> None:
    global TIMEOUT_S
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sizes-mb", type=float, nargs="+", default=[1, 10])
    ap.add_argument("--losses", type=float, nargs="+", default=[0.0, 0.05, 0.10])
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--servers", nargs="+", default=["sitl", "mavsdk", "sim"], choices=sorted(SERVERS))
    ap.add_argument("--clients", nargs="+", default=sorted(CLIENTS), choices=sorted(CLIENTS))
    ap.add_argument("--timeout-s", type=float, default=TIMEOUT_S, help="a client slower than this fails")
    args = ap.parse_args()
    TIMEOUT_S = args.timeout_s
    startup = mavftp_startup_s() if "mavftp" in args.clients else 0.0
    if startup:
        print(f"(mavftp start-up measured at {startup:.2f} s and subtracted from its times)")
    print(f"{'size':>6} {'loss':>5} {'server':<7} {'client':<24} {'s (median)':>10} {'MB/s':>6} {'ok':>4}")
    for mb in args.sizes_mb:
        data = np.random.default_rng(0).bytes(int(mb * 1_000_000))
        root = Path(tempfile.mkdtemp())
        (root / "scan.bin").write_bytes(data)
        for server_name in args.servers:
            for loss in args.losses:
                for client in args.clients:
                    label, fn, burst = CLIENTS[client]
                    times, ok = [], 0
                    for seed in range(args.seeds):
                        server = SERVERS[server_name](root)
                        relay = UdpRelay(
                            ("127.0.0.1", server.port),
                            FaultModel(drop=loss, delay_s=0.01, seed=seed),
                            back_sends=server.back_sends,
                        )
                        try:
                            with relay:
                                out = Path(tempfile.mkdtemp())
                                t = time.perf_counter()
                                extra = {"relay": relay} if fn is mavftp_client else {}
                                got = fn(relay.front_port, server.remote, out, burst, **extra)
                                took = time.perf_counter() - t - (startup if fn is mavftp_client else 0.0)
                                if isinstance(got, tuple):  # a client that reports its own time
                                    got, took = got
                                times.append(took)
                                ok += Path(got).read_bytes() == data
                        except Exception as exc:  # a failed or timed-out client is a row, not a crash
                            print(f"  {label} on {server_name}: {type(exc).__name__}: {str(exc)[:160]}")
                        finally:
                            server.close()
                    t = float(np.median(times)) if times else float("nan")
                    print(
                        f"{mb:5.0f}M {loss:5.0%} {server_name:<7} {label:<24} {t:10.1f} {mb / t:6.2f} "
                        f"{ok}/{args.seeds}",
                        flush=True,
                    )


if __name__ == "__main__":
    main()
