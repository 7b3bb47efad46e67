"""A real ArduPilot SITL as a separate program: found, started on free ports, watched, stopped.

Tests, benchmarks and ``vantage demo`` use it to talk to a real autopilot instead of the
built-in simulator. The binaries are looked for in ``$VANTAGE_SITL_DIR``, then in the
``shared/sitl`` folder beside the repository; any directory holding an ``arducopter`` or
``arduplane`` SITL build works (a ``copter.parm`` / ``plane.parm`` beside it is loaded as
the defaults, as ArduPilot's autotest does).

Ports: SITL derives every port it opens from its instance number (``-I N`` adds 10 N to
SERIAL0's TCP 5760, SERIAL1's 5762, SERIAL2's 5763, the physics ports 5501 and 9002-9005,
the RC input 5501). ``start`` picks an instance whose ports are all free, and retries
with another when SITL loses a race for one. SERIAL0 is either TCP (one client at a time;
SITL waits for the first before it boots) or ``udpclient`` to UDP 5760 + 10 N, as SITL
runs under MAVProxy.

SITL is GPL; it is run as a program and never linked or copied.
"""

from __future__ import annotations

import contextlib
import enum
import os
import random
import signal
import socket
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from gcs.link import Link
from gcs.mission_transfer import MissionClient
from missions.airframe import Airframe
from planning.errors import ExitCode, VantageError

REPO = Path(__file__).resolve().parents[1]
# beside a checkout (its pyproject.toml there); an installed package has no such neighbour
SHARED_SITL = REPO.parent / "shared" / "sitl" if (REPO / "pyproject.toml").is_file() else None
SINGAPORE_HOME = (1.2865, 103.8543, 10.0, 0.0)  # lat, lon, alt AMSL m, heading deg (run-sitl's)


# per airframe, ArduPilot's SITL program and its --model
SITL_BINARY = {Airframe.COPTER: "arducopter", Airframe.PLANE: "arduplane"}
SITL_MODEL = {Airframe.COPTER: "+", Airframe.PLANE: "plane"}


class SerialLink(enum.StrEnum):
    """How SERIAL0 reaches the GCS."""

    TCP = "tcp"  # SITL listens; the GCS connects with tcp:127.0.0.1:PORT
    UDP = "udp"  # SITL sends to a UDP port; the GCS listens with udpin:127.0.0.1:PORT


class SitlError(VantageError):
    """SITL could not be found, did not start, or died."""

    exit_code = ExitCode.SITL_FAILED


class SitlDied(SitlError):
    """The SITL process ended while it was in use: its fault, not the GCS's."""


def sitl_dir() -> Path | None:
    """Where the SITL binaries are, or None: ``$VANTAGE_SITL_DIR`` where it is set (and
    only there: the operator named it), else ``../shared/sitl`` beside a checkout."""
    env = os.environ.get("VANTAGE_SITL_DIR")
    candidates = [Path(env)] if env else [d for d in (SHARED_SITL,) if d is not None]
    for d in candidates:
        if any((d / SITL_BINARY[v]).is_file() for v in Airframe):
            return d
    return None


def find_binary(vehicle: Airframe | str) -> Path | None:
    vehicle = Airframe(vehicle)
    d = sitl_dir()
    if d is None:
        return None
    path = d / SITL_BINARY[vehicle]
    return path if path.is_file() and os.access(path, os.X_OK) else None


def missing_reason(vehicle: Airframe | str) -> str | None:
    """Why SITL for ``vehicle`` cannot run here (for a test's skip), or None when it can."""
    vehicle = Airframe(vehicle)
    if find_binary(vehicle) is not None:
        return None
    where = os.environ.get("VANTAGE_SITL_DIR") or SHARED_SITL
    looked = f"in {where}" if where else "(no VANTAGE_SITL_DIR, and no ../shared/sitl beside a checkout)"
    return f"no ArduPilot SITL {SITL_BINARY[vehicle]} binary {looked} (set VANTAGE_SITL_DIR to a SITL build)"


def _instance_ports(instance: int) -> tuple[list[int], list[int]]:
    base = 10 * instance
    tcp = [5760 + base, 5762 + base, 5763 + base]
    # the last: SERIAL0's UDP port in udpclient mode (see ``start``)
    udp = [5501 + base, 5502 + base, 9002 + base, 9003 + base, 9005 + base, 5760 + base]
    return tcp, udp


def _port_free(port: int, kind: int) -> bool:
    with socket.socket(socket.AF_INET, kind) as s:
        if kind == socket.SOCK_STREAM:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(("0.0.0.0", port))
        except OSError:
            return False
    return True


def _free_instance(rng: random.Random) -> int:
    for _ in range(200):
        n = rng.randrange(20, 250)  # SITL keeps the instance in a byte
        tcp, udp = _instance_ports(n)
        if all(_port_free(p, socket.SOCK_STREAM) for p in tcp) and all(
            _port_free(p, socket.SOCK_DGRAM) for p in udp
        ):
            return n
    raise SitlError("no SITL instance with free ports found")


@dataclass
class Sitl:
    """One running SITL process (``Sitl.start(...)``; ``stop()`` or a ``with`` block ends it)."""

    vehicle: Airframe
    process: subprocess.Popen
    instance: int
    url: str
    workdir: Path
    log_path: Path
    home: tuple[float, float, float, float]
    speedup: float
    _own_dir: tempfile.TemporaryDirectory | None = field(default=None, repr=False)  # removed by stop()

    @classmethod
    def start(
        cls,
        vehicle: Airframe | str,
        *,
        speedup: float = 5.0,
        home: tuple[float, float, float, float] = SINGAPORE_HOME,
        serial0: SerialLink = SerialLink.UDP,
        defaults: tuple[Path, ...] = (),
    ) -> Sitl:
        """A booted SITL in a working directory of its own (removed by ``stop``);
        ``defaults`` are parameter files loaded after the vehicle's own ``.parm``."""
        vehicle = Airframe(vehicle)
        binary = find_binary(vehicle)
        if binary is None:
            raise SitlError(missing_reason(vehicle) or "no SITL")
        own = tempfile.TemporaryDirectory(prefix=f"vantage-sitl-{vehicle}-")
        workdir = Path(own.name)
        parm = binary.parent / f"{vehicle}.parm"
        defaults_arg = ",".join(str(p) for p in ((parm,) if parm.is_file() else ()) + tuple(defaults))
        rng = random.Random(os.getpid() ^ time.monotonic_ns())
        last_error = ""
        for _attempt in range(5):
            instance = _free_instance(rng)
            args = [str(binary), "--model", SITL_MODEL[vehicle], "-I", str(instance)]
            args += ["--home", ",".join(f"{v:.8g}" for v in home), "--speedup", f"{speedup:g}"]
            if defaults_arg:
                args += ["--defaults", defaults_arg]
            if serial0 is SerialLink.UDP:
                # the instance's own number, not a free port picked here: an ephemeral port
                # released before the GCS binds it can be handed to a parallel test, and
                # pymavlink's udpin binds with SO_REUSEADDR, so two ground stations would
                # share one vehicle's packets. The instance is SITL's alone: a second SITL
                # with it fails to bind its TCP ports and is retried on another
                port = _instance_ports(instance)[1][-1]
                args += ["--uartA", f"udpclient:127.0.0.1:{port}"]
                url = f"udpin:127.0.0.1:{port}"
            else:
                url = f"tcp:127.0.0.1:{5760 + 10 * instance}"
            log_path = workdir / f"sitl-{instance}.log"
            with log_path.open("wb") as log:
                proc = subprocess.Popen(
                    args, cwd=workdir, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL
                )
            sitl = cls(vehicle, proc, instance, url, workdir, log_path, home, speedup, own)
            if sitl._booted(serial0):
                return sitl
            last_error = sitl.log_tail()
            sitl._end_process()  # a lost port race: try another instance in the same directory
        own.cleanup()
        raise SitlError(f"SITL {vehicle} did not start: {last_error}")

    def _booted(self, serial0: SerialLink, timeout_s: float = 20.0) -> bool:
        """The process is up and SERIAL0 is open (it printed its port, or a bind failed)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                return False
            text = self.log_tail(4000)
            if "bind failed" in text or "Address already in use" in text:
                return False
            ready = (
                "Waiting for connection" in text if serial0 is SerialLink.TCP else "UDP connection" in text
            )
            if ready:
                return True
            time.sleep(0.05)
        return False

    @property
    def serial1_url(self) -> str:
        """SERIAL1 (``--uartB``), a TCP server SITL opens beside SERIAL0 (a second GCS or a payload)."""
        return f"tcp:127.0.0.1:{5762 + 10 * self.instance}"

    def wait_serial1(self, timeout_s: float = 30.0) -> None:
        """Until SERIAL1's TCP server listens. SITL opens it after SERIAL0 (its log says
        "Serial port N on TCP port P"); a payload that connects sooner is refused, and
        pymavlink gives up after three tries (a loaded CI machine saw the rig fail so)."""
        port = self.serial1_url.rsplit(":", 1)[1]
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.check_alive()
            text = self.log_tail(1 << 16)
            if f"on TCP port {port}" in text:
                return
            if "bind failed" in text or "Address already in use" in text:
                break  # another process holds the port: no use waiting
            time.sleep(0.05)
        last = (self.log_tail(400).strip().splitlines() or ["(empty log)"])[-1]
        raise SitlError(
            f"SITL {self.vehicle}: SERIAL1 (TCP {port}) was not open after {timeout_s:g} s (log: {last})"
        )

    def wait_ready(self, timeout_s: float = 90.0) -> float:
        """Wait until the autopilot has a home (its GPS and EKF are up); seconds it took.

        Opens and closes its own connection (SITL takes a new one after, on TCP and UDP)."""
        started = time.monotonic()
        with Link.open(self.url) as link:
            deadline = started + timeout_s
            while True:
                self.check_alive()
                left = deadline - time.monotonic()
                if left <= 0:
                    raise SitlError(f"SITL {self.vehicle} had no home after {timeout_s:g} s")
                try:
                    info = link.wait_vehicle(min(left, 5.0))
                except VantageError:
                    continue
                if MissionClient(link, info).vehicle_home() is not None:
                    return time.monotonic() - started
                time.sleep(0.5)

    def alive(self) -> bool:
        return self.process.poll() is None

    def check_alive(self) -> None:
        """Raise ``SitlDied`` (with the end of its log) if SITL is gone."""
        if not self.alive():
            raise SitlDied(
                f"SITL {self.vehicle} (instance {self.instance}) died with exit code "
                f"{self.process.returncode}: {self.log_tail(600)}"
            )

    def log_tail(self, limit: int = 1500) -> str:
        with contextlib.suppress(OSError):
            data = self.log_path.read_bytes()[-limit:]
            return data.decode(errors="replace").strip()
        return ""

    def stop(self) -> None:
        """End the process and remove the working directory."""
        self._end_process()
        if self._own_dir is not None:
            self._own_dir.cleanup()
            self._own_dir = None

    def ask_to_end(self) -> None:
        """SIGTERM, not waited for (``stop`` waits)."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)

    def _end_process(self) -> None:
        """SIGTERM, then SIGKILL after 5 s."""
        if self.process.poll() is None:
            self.ask_to_end()
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=5)

    def __enter__(self) -> Sitl:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
