"""MAVLink 2 message signing keys: 32 bytes, stored as hex in a file only its owner can read.

The key never appears in logs or output; a key file readable by others is refused.
"""

from __future__ import annotations

import os
import secrets
import stat
from pathlib import Path

from planning.errors import InputError

KEY_BYTES = 32


def read_signing_key(path: str | Path) -> bytes:
    path = Path(path)
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        raise InputError(f"{path}: signing key file not found") from None
    if mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise InputError(
            f"{path}: signing key file must be private (chmod 600), it is {stat.S_IMODE(mode):o}"
        )
    text = path.read_text(encoding="ascii", errors="replace").strip()
    try:
        key = bytes.fromhex(text)
    except ValueError:
        raise InputError(f"{path}: signing key must be {KEY_BYTES} bytes written as hex") from None
    if len(key) != KEY_BYTES:
        raise InputError(f"{path}: signing key must be {KEY_BYTES} bytes, the file holds {len(key)}")
    return key


def write_signing_key(path: str | Path) -> Path:
    """A new random key, created with mode 0600 (never world-readable, not even briefly)."""
    path = Path(path)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w", encoding="ascii") as f:
        f.write(secrets.token_hex(KEY_BYTES) + "\n")
    return path
