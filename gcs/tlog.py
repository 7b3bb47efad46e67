"""Telemetry logs: every packet of a session, in both directions, as a standard .tlog.

The format is the one pymavlink, MAVProxy, QGroundControl and Mission Planner read: each
record is the time it was seen (microseconds since the Unix epoch, 8 bytes big-endian)
followed by the raw MAVLink packet. pymavlink's own ``setup_logfile`` records what is
received only; a session's log must also hold what the GCS commanded, so the link writes
both here. Each record is one unbuffered write: a session that ends by Ctrl-C, a lost
link or a crash of the GCS loses nothing it had seen.

A log is flight data and may be read by anyone who gets the file, so it is created 0600
in a 0700 folder (``planning.private_files``), and a SETUP_SIGNING message is never
written with its key: it is recorded with the key zeroed (``gcs.tlog_redaction``),
followed by a STATUSTEXT of the GCS's own saying so. An existing file is appended to only
when asked (``append``): three sessions in one log replay as one.
"""

from __future__ import annotations

import os
import struct
import threading
import time
from pathlib import Path

from gcs.mavlink import GCS_SYSTEM_ID
from gcs.state_dir import state_dir
from gcs.tlog_redaction import redact_signing_key, redaction_note
from planning.errors import InputError
from planning.private_files import make_folder_private, open_private, private_folder

TIMESTAMP = struct.Struct(">Q")
LOG_DIR_ENV = "VANTAGE_LOG_DIR"


def default_log_dir() -> Path:
    """``$VANTAGE_LOG_DIR``, else ``$XDG_STATE_HOME/vantage/tlogs`` (``~/.local/state``)."""
    if os.environ.get(LOG_DIR_ENV):
        return Path(os.environ[LOG_DIR_ENV])
    return state_dir() / "tlogs"


def new_log_path(command: str) -> Path:
    """A fresh file name in the default folder: the time, the command, the process (and a
    count, for a second session of one process within the same second)."""
    stem = f"{time.strftime('%Y%m%d-%H%M%S')}-{command}-{os.getpid()}"
    path, n = default_log_dir() / f"{stem}.tlog", 1
    while path.exists():
        n += 1
        path = default_log_dir() / f"{stem}-{n}.tlog"
    return path


class TlogWriter:
    """Appends timestamped packets to ``path``; safe to call from the reader and senders."""

    def __init__(self, path: str | Path, append: bool = False, gcs_system_id: int = GCS_SYSTEM_ID) -> None:
        self.path = Path(path)
        self._gcs_system_id = gcs_system_id
        if self.path.exists() and not append:
            raise InputError(
                f"{self.path}: the telemetry log exists; give another file, or --tlog-append to add"
                " this session to it"
            )
        try:
            if self.path.parent == default_log_dir():
                make_folder_private(self.path.parent)
            else:
                private_folder(self.path.parent)
            flags = os.O_WRONLY | os.O_CREAT | (os.O_APPEND if append else os.O_EXCL)
            self._fd = open_private(self.path, flags)
        except OSError as exc:
            raise InputError(f"{self.path}: cannot write the telemetry log ({exc.strerror or exc})") from None
        self._lock = threading.Lock()
        self.packets = 0
        self.redacted = 0  # SETUP_SIGNING messages written with their key zeroed

    def record(self, packet: bytes, at_s: float | None = None) -> None:
        packet = bytes(packet)
        safe = redact_signing_key(packet)
        with self._lock:  # stamped under the lock: the log's times never run backwards
            if self._fd < 0:
                return
            stamp = TIMESTAMP.pack(int((time.time() if at_s is None else at_s) * 1e6))
            if safe is None:
                os.write(self._fd, stamp + packet)
            else:
                note = redaction_note(self._gcs_system_id)
                os.write(self._fd, stamp + safe + stamp + note)
                self.redacted += 1
            self.packets += 1

    def close(self) -> None:
        with self._lock:
            if self._fd >= 0:
                os.close(self._fd)
                self._fd = -1
