"""Sharing the vehicle's link with other ground stations, as MAVProxy's ``--out`` does.

Everything the vehicle sends is passed on, unchanged, to every ``--out`` connection (a
safety pilot's QGroundControl, a second Vantage); everything they send goes to the
vehicle, unchanged (a signed packet stays signed). The link does not take their traffic
for its own: a reply the vehicle addresses to another system is forwarded but not handed
to Vantage's protocol clients (``Link`` routes by target system), so a mission upload from
QGC and one from Vantage each see only their own acknowledgements. Give the other ground
station a system id of its own (QGC's default, 255, is also Vantage's): ``on_message``
shows the link each message they send, so a heartbeat with Vantage's own id is named.
Each ``--out`` connection is read by its own thread and written by the link's reader, so
it is a ``GuardedConnection`` too.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable

from gcs.guarded_connection import GuardedConnection


class Forwarder:
    """The ``--out`` connections of one link and a reader thread for each."""

    def __init__(self, outs: list, to_vehicle, on_message: Callable[[object], None] | None = None) -> None:
        """``outs``: pymavlink connections; ``to_vehicle(packet)`` writes raw bytes onward;
        ``on_message(msg)`` sees every message another ground station sent."""
        self.outs = [GuardedConnection(c) for c in outs]
        self._to_vehicle = to_vehicle
        self._on_message = on_message
        self._stop = threading.Event()
        self.to_others = 0
        self.from_others = 0
        self._threads = [
            threading.Thread(target=self._read_loop, args=(c,), name=f"forward {i}", daemon=True)
            for i, c in enumerate(self.outs)
        ]
        for t in self._threads:
            t.start()

    def from_vehicle(self, packet: bytes) -> None:
        for out in self.outs:
            with contextlib.suppress(OSError):  # another GCS that went away is not the vehicle's loss
                out.write(packet)
                self.to_others += 1

    def _read_loop(self, out: GuardedConnection) -> None:
        while not self._stop.is_set():
            try:
                msg = out.recv_msg()
            except Exception:  # another GCS's garbage must not end the sharing
                msg = None
                self._stop.wait(0.05)
            if msg is None:
                out.select(0.05)
                continue
            if msg.get_type() == "BAD_DATA":
                continue
            self._to_vehicle(bytes(msg.get_msgbuf()))
            self.from_others += 1
            if self._on_message is not None:
                with contextlib.suppress(Exception):
                    self._on_message(msg)

    def close(self) -> None:
        self._stop.set()
        for t in self._threads:
            t.join(timeout=2.0)
        for out in self.outs:
            out.close()
