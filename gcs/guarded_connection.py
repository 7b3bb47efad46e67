"""One pymavlink connection that several threads read and write: every touch under one lock.

pymavlink's connections are not thread-safe. A UDP server (``udpin:``) adds each new
peer to a set while reading and iterates the same set while writing, so a reader thread
and a sender racing on it raise ``RuntimeError: Set changed size during iteration`` (seen
with two vehicles on one port during an upload: it killed the GCS heartbeat thread). The
signing state (its timestamp) is shared by encoding and decoding too. Every pymavlink
read here is non-blocking (sockets are non-blocking, serial ports have timeout 0), so
holding the lock across a read costs a sender microseconds; the wait for data
(``select``) happens outside it.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator


class GuardedConnection:
    """A pymavlink connection whose reads, writes and signing changes never interleave."""

    def __init__(self, conn) -> None:
        self.conn = conn
        self._lock = threading.Lock()

    @property
    def mav(self):
        """The encoder, for building messages (``guarded.mav.heartbeat_encode(...)``)."""
        return self.conn.mav

    def send(self, msg) -> bytes:
        """Pack (sign, where a key is set) and write ``msg``; the bytes that went out."""
        with self._lock:
            self.conn.mav.send(msg)
            return bytes(msg.get_msgbuf())

    def write(self, packet: bytes) -> None:
        """Raw bytes, as they are (a packet another ground station sent)."""
        with self._lock:
            self.conn.write(packet)

    def recv_msg(self):
        with self._lock:
            return self.conn.recv_msg()

    def select(self, timeout_s: float) -> None:
        """Wait up to ``timeout_s`` for data; outside the lock, so senders are not held."""
        with contextlib.suppress(OSError, ValueError):
            self.conn.select(timeout_s)

    @contextlib.contextmanager
    def locked(self) -> Iterator[object]:
        """The bare connection, for a change no other thread may see half-done (signing)."""
        with self._lock:
            yield self.conn

    def close(self) -> None:
        with self._lock, contextlib.suppress(Exception):
            self.conn.close()
