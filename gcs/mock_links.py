"""Links that misbehave on purpose, reproducibly: loss, delay with jitter, duplication,
reordering and corruption with given probabilities and a seed.

``memory_link_pair()`` gives two connected pymavlink connections in one process (no
sockets); ``UdpRelay`` sits between two UDP endpoints (e.g. the GCS and MAVSDK's
vehicle-side servers). Both apply a ``FaultModel`` per packet and per direction.
"""

from __future__ import annotations

import contextlib
import heapq
import random
import socket
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from gcs.mavlink import GCS_COMPONENT_ID, GCS_SYSTEM_ID, mavutil, message_id

__all__ = ["FaultModel", "UdpRelay", "free_udp_port", "memory_link_pair", "message_id"]


@dataclass(frozen=True)
class FaultModel:
    """What happens to each packet on its way, drawn from ``seed``'s random stream."""

    drop: float = 0.0
    delay_s: float = 0.0
    jitter_s: float = 0.0
    duplicate: float = 0.0
    reorder: float = 0.0  # probability of an extra delay that lets later packets overtake
    reorder_delay_s: float = 0.03
    corrupt: float = 0.0
    seed: int = 0
    # drops every packet it answers True for (raw bytes): a fault aimed at one message,
    # such as the final MISSION_ACK (``message_id`` reads its id)
    drop_if: Callable[[bytes], bool] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        for name in ("drop", "duplicate", "reorder", "corrupt"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"fault probability {name} must be within 0..1")


class _Scheduler:
    """Applies a fault model to packets and releases them at their delivery times."""

    def __init__(self, faults: FaultModel, stream: int) -> None:
        self.faults = faults
        self.rng = random.Random(faults.seed * 1_000_003 + stream)
        self._heap: list[tuple[float, int, bytes]] = []
        self._count = 0
        self.cond = threading.Condition()
        self.sent = self.dropped = self.duplicated = self.corrupted = 0

    def push(self, data: bytes) -> None:
        f, rng = self.faults, self.rng
        now = time.monotonic()
        with self.cond:
            self.sent += 1
            if rng.random() < f.drop or (f.drop_if is not None and f.drop_if(data)):
                self.dropped += 1
                return
            copies = 2 if rng.random() < f.duplicate else 1
            self.duplicated += copies - 1
            for _ in range(copies):
                payload = data
                if rng.random() < f.corrupt and data:
                    i = rng.randrange(len(data))
                    payload = data[:i] + bytes([data[i] ^ (1 + rng.randrange(255))]) + data[i + 1 :]
                    self.corrupted += 1
                delay = f.delay_s + (rng.uniform(0, f.jitter_s) if f.jitter_s else 0.0)
                if rng.random() < f.reorder:
                    delay += f.reorder_delay_s
                self._count += 1
                heapq.heappush(self._heap, (now + delay, self._count, payload))
            self.cond.notify_all()

    def pop_ready(self) -> bytes | None:
        with self.cond:
            if self._heap and self._heap[0][0] <= time.monotonic():
                return heapq.heappop(self._heap)[2]
            return None

    def wait(self, timeout_s: float) -> None:
        with self.cond:
            if self._heap:
                timeout_s = min(timeout_s, max(self._heap[0][0] - time.monotonic(), 0.0))
            if timeout_s > 0:
                self.cond.wait(timeout_s)

    def next_due_s(self) -> float | None:
        with self.cond:
            return self._heap[0][0] if self._heap else None


class MemoryConnection(mavutil.mavfile):
    """One end of an in-process MAVLink pipe, usable wherever a pymavlink connection is."""

    def __init__(self, inbox: _Scheduler, source_system: int, source_component: int, name: str) -> None:
        self._inbox = inbox
        self._peer: _Scheduler | None = None
        self._closed = False
        super().__init__(None, name, source_system=source_system, source_component=source_component)

    def recv(self, n=None) -> bytes:
        data = self._inbox.pop_ready()
        return data or b""

    def write(self, buf) -> None:
        if not self._closed and self._peer is not None:
            self._peer.push(bytes(buf))

    def select(self, timeout) -> bool:
        self._inbox.wait(timeout)
        return True

    def set_faults(self, faults: FaultModel) -> None:
        """Change what happens to the packets this end sends from now on (e.g. cut the link)."""
        if self._peer is not None:
            with self._peer.cond:
                self._peer.faults = faults

    def close(self) -> None:
        self._closed = True


def memory_link_pair(
    faults: FaultModel = FaultModel(),
    *,
    gcs_ids: tuple[int, int] = (GCS_SYSTEM_ID, GCS_COMPONENT_ID),
    vehicle_ids: tuple[int, int] = (1, 1),
    faults_back: FaultModel | None = None,
):
    """(gcs_end, vehicle_end): packets from the GCS meet ``faults``, replies ``faults_back``."""
    to_vehicle = _Scheduler(faults, 1)
    to_gcs = _Scheduler(faults_back or faults, 2)
    gcs = MemoryConnection(to_gcs, *gcs_ids, name="memory:gcs")
    vehicle = MemoryConnection(to_vehicle, *vehicle_ids, name="memory:vehicle")
    gcs._peer, vehicle._peer = to_vehicle, to_gcs
    return gcs, vehicle


class UdpRelay:
    """A lossy UDP hop: clients send to ``front_port``; the relay forwards to ``back``.

    The relay learns the client's address from its first datagram. Both directions meet
    their ``FaultModel``. ``stop()`` closes the sockets and joins the threads. With
    ``back_sends=True`` the vehicle is the one that sends first (ArduPilot SITL's
    ``--uartA udpclient:HOST:PORT``): the relay listens on ``back`` and answers whoever
    sent there. ``tap(data)``, if given, sees each datagram from the client as it arrives
    (before its faults): what the vehicle side is sent, for a test to time.
    """

    def __init__(
        self,
        back: tuple[str, int],
        faults: FaultModel = FaultModel(),
        faults_back: FaultModel | None = None,
        host: str = "127.0.0.1",
        back_sends: bool = False,
        tap=None,
    ) -> None:
        self.tap = tap
        self.back: tuple[str, int] | None = None if back_sends else back
        self.front = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.front.bind((host, 0))
        self.front_port = self.front.getsockname()[1]
        self.rear = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.rear.bind(back if back_sends else (host, 0))
        self.client: tuple[str, int] | None = None
        self._to_back = _Scheduler(faults, 1)
        self._to_front = _Scheduler(faults_back or faults, 2)
        self._stop = threading.Event()
        self._threads = [
            threading.Thread(target=self._receive, args=(self.front, self._to_back, True), daemon=True),
            threading.Thread(target=self._receive, args=(self.rear, self._to_front, False), daemon=True),
            threading.Thread(target=self._deliver, args=(self._to_back, self.rear, True), daemon=True),
            threading.Thread(target=self._deliver, args=(self._to_front, self.front, False), daemon=True),
        ]
        for t in self._threads:
            t.start()

    @property
    def faults(self) -> FaultModel:
        """The faults on the way to the back (the vehicle's side)."""
        return self._to_back.faults

    def set_faults(self, faults: FaultModel, faults_back: FaultModel | None = None) -> None:
        """New faults from now on (``FaultModel(drop=1.0)``: the link goes dark both ways)."""
        self._to_back.faults = faults
        self._to_front.faults = faults_back or faults

    @property
    def stats(self) -> dict[str, int]:
        a, b = self._to_back, self._to_front
        return {
            "sent": a.sent + b.sent,
            "dropped": a.dropped + b.dropped,
            "duplicated": a.duplicated + b.duplicated,
            "corrupted": a.corrupted + b.corrupted,
        }

    def _receive(self, sock: socket.socket, sched: _Scheduler, from_client: bool) -> None:
        sock.settimeout(0.1)
        while not self._stop.is_set():
            try:
                data, addr = sock.recvfrom(65535)
            except (TimeoutError, OSError):
                continue
            if from_client:
                self.client = addr
                if self.tap is not None:
                    self.tap(data)
            elif self.back is None:
                self.back = addr
            sched.push(data)

    def _deliver(self, sched: _Scheduler, sock: socket.socket, to_back: bool) -> None:
        while not self._stop.is_set():
            data = sched.pop_ready()
            if data is None:
                sched.wait(0.05)
                continue
            target = self.back if to_back else self.client
            if target is not None:
                with contextlib.suppress(OSError):
                    sock.sendto(data, target)

    def stop(self) -> None:
        self._stop.set()
        for sched in (self._to_back, self._to_front):
            with sched.cond:
                sched.cond.notify_all()
        for t in self._threads:
            t.join(timeout=2.0)
        self.front.close()
        self.rear.close()

    def __enter__(self) -> UdpRelay:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def free_udp_port(host: str = "127.0.0.1") -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind((host, 0))
        return s.getsockname()[1]
