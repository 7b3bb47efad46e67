"""Writing an output file whole or not at all.

A plan, a mission or a picture half-written when the disk fills, the process is killed or
a renderer raises would be read later as if it were complete (a mission file cut after
item 40 is a valid mission of 40 items). Every output is written to a hidden file beside
its target and renamed over it only when complete (``os.replace`` is atomic on POSIX);
an unwritable target (a directory, a missing folder, no permission) is one clear error
before anything is written. ``private=True`` gives the file mode 0600
(``planning.private_files``): flight records and downloaded scans.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from planning.errors import InputError
from planning.private_files import FILE_MODE, private_folder


def check_writable(path: str | Path) -> Path:
    """``path`` if a file can be written there; else one clear error (checked again on writing)."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{path}: is a directory; give a file name to write")
    if not path.parent.is_dir():
        raise InputError(f"{path}: folder {path.parent} does not exist")
    if not os.access(path.parent, os.W_OK):
        raise InputError(f"{path}: cannot write in {path.parent} (permission denied)")
    return path


@contextlib.contextmanager
def atomic_path(path: str | Path, private: bool = False) -> Iterator[Path]:
    """A temporary path (same folder and suffix) to write; it becomes ``path`` on success.
    mkstemp creates it 0600; it is opened to the umask's usual mode unless ``private``."""
    target = check_writable(path)
    try:
        fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=target.suffix)
    except OSError as exc:
        raise InputError(f"{target}: could not write ({exc.strerror or exc})") from None
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, FILE_MODE if private else 0o644 & ~_umask())
        os.replace(tmp, target)
    except OSError as exc:
        raise InputError(f"{target}: could not write ({exc.strerror or exc})") from None
    finally:
        tmp.unlink(missing_ok=True)


def write_text_atomic(path: str | Path, text: str, private: bool = False) -> Path:
    with atomic_path(path, private) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_bytes_atomic(path: str | Path, data: bytes, private: bool = False) -> Path:
    with atomic_path(path, private) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def _umask() -> int:
    """The process's umask. Read from /proc where it can be: setting it to read it back
    (the portable way) would let another thread create a file with no mask meanwhile."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o077)
    os.umask(mask)
    return mask


def writable_folder(path: str | Path, private: bool = False) -> Path:
    """``path`` created if missing, as a folder files can be written in; else one clear error.
    ``private``: the folders it creates are 0700 (flight records)."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"{path}: is a file, not a folder to write in")
    try:
        if private:
            private_folder(path)
        else:
            path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{path}: cannot create the folder ({exc.strerror or exc})") from None
    if not os.access(path, os.W_OK):
        raise InputError(f"{path}: cannot write in this folder (permission denied)")
    return path
