"""Files that may hold flight data or secrets: created for their owner alone.

A telemetry log holds every position the aircraft flew and every command it was sent; a
crash log holds the command line; a downloaded scan is a picture of someone's roof. On a
shared machine none of them may be readable by others, not even for the moment between
creating a file and changing its mode: each is created with mode 0600 (``os.open``'s mode,
not a ``chmod`` afterwards) in a folder of mode 0700 where Vantage makes the folder.
A folder the user named and that already exists is left as it is (it is theirs), but
what Vantage writes in it is still 0600.
"""

from __future__ import annotations

import os
from pathlib import Path

FILE_MODE = 0o600
FOLDER_MODE = 0o700


def private_folder(path: str | Path) -> Path:
    """``path`` and any missing parents created 0700; an existing folder is left as it is."""
    path = Path(path)
    missing = []
    p = path
    while not p.exists() and p != p.parent:
        missing.append(p)
        p = p.parent
    for folder in reversed(missing):
        folder.mkdir(mode=FOLDER_MODE, exist_ok=True)
        os.chmod(folder, FOLDER_MODE)  # mkdir's mode passes through the umask; this may not
    return path


def make_folder_private(path: str | Path) -> Path:
    """``path`` created if missing and, being Vantage's own (its state folder), made 0700."""
    path = private_folder(path)
    os.chmod(path, FOLDER_MODE)
    return path


def open_private(path: str | Path, flags: int) -> int:
    """``os.open(path, flags)`` creating the file 0600 (an existing file is made 0600 too)."""
    fd = os.open(path, flags, FILE_MODE)
    os.fchmod(fd, FILE_MODE)
    return fd


def write_private_bytes(path: str | Path, data: bytes) -> Path:
    """``data`` into a new or truncated file of mode 0600."""
    fd = open_private(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    with os.fdopen(fd, "wb") as f:
        f.write(data)
    return Path(path)


def write_private_text(path: str | Path, text: str) -> Path:
    return write_private_bytes(path, text.encode("utf-8"))
