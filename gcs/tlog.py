"""Telemetry logs: every packet of a session, in both directions, as a standard .tlog.

The format is the one pymavlink, MAVProxy, QGroundControl and Mission Planner read: each
record is the time it was seen (microseconds since the Unix epoch, 8 bytes big-endian)
followed by the raw MAVLink packet. pymavlink's own ``setup_logfile`` records what is
received only; a session's log must also hold what the GCS commanded, so the link writes
both here. Each record is one unbuffered write: a session that ends by Ctrl-C, a lost
link or a crash of the GCS loses nothing it had seen.
"""

from __future__ import annotations

import os
import struct
import threading
import time
from pathlib import Path

from gcs.state_dir import state_dir
from planning.errors import InputError

TIMESTAMP = struct.Struct(">Q")
LOG_DIR_ENV = "VANTAGE_LOG_DIR"


def default_log_dir() -> Path:
    """``$VANTAGE_LOG_DIR``, else ``$XDG_STATE_HOME/vantage/tlogs`` (``~/.local/state``)."""
    if os.environ.get(LOG_DIR_ENV):
        return Path(os.environ[LOG_DIR_ENV])
    return state_dir() / "tlogs"


def new_log_path(command: str) -> Path:
    """A fresh file name in the default folder: the time, the command, the process."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return default_log_dir() / f"{stamp}-{command}-{os.getpid()}.tlog"


class TlogWriter:
    """Appends timestamped packets to ``path``; safe to call from the reader and senders."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        except OSError as exc:
            raise InputError(f"{self.path}: cannot write the telemetry log ({exc.strerror or exc})") from None
        self._lock = threading.Lock()
        self.packets = 0

    def record(self, packet: bytes, at_s: float | None = None) -> None:
        with self._lock:  # stamped under the lock: the log's times never run backwards
            if self._fd < 0:
                return
            stamp = TIMESTAMP.pack(int((time.time() if at_s is None else at_s) * 1e6))
            os.write(self._fd, stamp + bytes(packet))
            self.packets += 1

    def close(self) -> None:
        with self._lock:
            if self._fd >= 0:
                os.close(self._fd)
                self._fd = -1
