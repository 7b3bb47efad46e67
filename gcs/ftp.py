"""MAVLink FTP client (https://mavlink.io/en/services/ftp.html): list, download with burst
reads and gap filling, CRC32 check, resume, progress and cancel.

Written to the protocol spec rather than on ``pymavlink.mavftp``: that module is
GPL-3.0-or-later, which does not fit Vantage's licence, and against MAVSDK's FtpServer it
misses the end-of-file reply of a burst read and times out. This client does not wait for
that reply: it knows the file's size from OpenFileRO, so it is done when every byte has
arrived, whichever reply ended the burst.

A download opens the file, asks for a burst from the first missing byte, and collects
what arrives. When the burst ends (burst_complete, end of file, or silence), the bytes
lost on the way are read back with ReadFile requests, several in flight at once, each
retried on timeout; a long stretch still missing (PX4 stops bursts after about 35 KB)
gets a new burst. Servers that ignore the requested burst size (PX4) are fine: only
offsets matter. Every request has its own sequence number, and replies are matched on
it and the request opcode, so late or duplicated replies cannot be mistaken for fresh
ones.

Remote names never choose local paths: ``safe_local_name`` keeps only a base name of
ordinary characters, so ``..``, absolute paths or odd characters from a listing or a
``file_url`` cannot write outside the download directory.
"""

from __future__ import annotations

import contextlib
import re
import secrets
import struct
import threading
import time
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from gcs.link import Link
from gcs.rtt import RttEstimator
from planning.atomic_file import write_bytes_atomic
from planning.errors import ExitCode, VantageError
from planning.private_files import private_folder, write_private_bytes

DATA_MAX = 239
HEADER = struct.Struct("<HBBBBBBI")  # seq, session, opcode, size, req_opcode, burst_complete, pad, offset

OP_NONE, OP_TERMINATE, OP_RESET, OP_LIST, OP_OPEN_RO, OP_READ = 0, 1, 2, 3, 4, 5
OP_CRC32, OP_BURST = 14, 15
OP_ACK, OP_NAK = 128, 129
NAK_NAMES = {
    0: "none",
    1: "failed",
    2: "failed (errno)",
    3: "invalid data size",
    4: "invalid session",
    5: "no sessions available",
    6: "end of file",
    7: "unknown command",
    8: "file exists",
    9: "file protected",
    10: "file not found",
}
NAK_EOF = 6
READ_TRIES = 30  # per chunk, before the download is given up (30 % loss each way: 1e-9 to fail)
TICK_S = 0.2  # a download reports progress (and so runs its caller's watch) at least this often
# what an open answers while another session holds the vehicle's one open file
STALE_SESSION_NAKS = {1, 4, 5}  # failed, invalid session, no sessions available


class FtpError(VantageError):
    """The vehicle refused or never answered an FTP request."""

    exit_code = ExitCode.FTP_FAILED


class FtpCancelled(FtpError):
    exit_code = ExitCode.CANCELLED


@dataclass(frozen=True)
class FtpReply:
    seq: int
    session: int
    opcode: int
    size: int
    req_opcode: int
    burst_complete: bool
    offset: int
    data: bytes

    @property
    def nak(self) -> int | None:
        return self.data[0] if self.opcode == OP_NAK and self.data else None


@dataclass(frozen=True)
class DirEntry:
    name: str
    is_dir: bool
    size: int


def encode(
    seq: int, session: int, opcode: int, offset: int = 0, data: bytes = b"", size: int | None = None
) -> bytes:
    if len(data) > DATA_MAX:
        raise ValueError(f"FTP payload data is at most {DATA_MAX} bytes")
    n = len(data) if size is None else size
    return HEADER.pack(seq & 0xFFFF, session, opcode, n, 0, 0, 0, offset) + data.ljust(DATA_MAX, b"\0")


def decode(payload) -> FtpReply:
    raw = bytes(payload)
    seq, session, opcode, size, req, burst, _, offset = HEADER.unpack_from(raw)
    return FtpReply(
        seq, session, opcode, size, req, bool(burst), offset, raw[HEADER.size : HEADER.size + size]
    )


def ftp_crc32(data: bytes) -> int:
    """The CRC32 MAVLink FTP servers report (PX4's and ArduPilot's crc32part, MAVSDK's):
    the reflected 0xEDB88320 polynomial from a zero register, with no final inversion -
    zlib's CRC32 with its initial and final inversions undone."""
    return ~zlib.crc32(data, 0xFFFFFFFF) & 0xFFFFFFFF


SAFE = re.compile(r"[^A-Za-z0-9._-]")
MFTP_URL = re.compile(r"^mftp://(?:\[;comp=(\d{1,3})\])?(/?[^\0]*)$")


def parse_mftp_url(url: str) -> tuple[int | None, str]:
    """``mftp://[;comp=1]/scans/a.ply`` -> (1, "/scans/a.ply"): the component that serves
    the file (None: the one that announced it) and its path on that component."""
    m = MFTP_URL.match(url.strip())
    if m is None or not m.group(2):
        raise FtpError(f"not a MAVLink FTP URL: {url!r}")
    comp = int(m.group(1)) if m.group(1) else None
    if comp is not None and not 1 <= comp <= 255:
        raise FtpError(f"MAVLink FTP URL names component {comp}, outside 1..255")
    return comp, m.group(2)


def safe_local_name(remote: str) -> str:
    """A local file name for ``remote`` that cannot leave its directory."""
    base = remote.replace("\\", "/").rstrip("/").split("/")[-1]
    base = SAFE.sub("_", base).lstrip(".")
    return base[:128] or "download"


def _first_long_run(got: bytearray, min_chunks: int) -> int | None:
    """The first chunk of the first stretch of over ``min_chunks`` missing chunks, or None."""
    k = got.find(b"\0")
    while k >= 0:
        end = got.find(b"\1", k)
        end = len(got) if end < 0 else end
        if end - k > min_chunks:
            return k
        k = got.find(b"\0", end)
    return None


class FtpClient:
    """The GCS side of MAVLink FTP over a shared ``Link``."""

    def __init__(
        self,
        link: Link,
        target_system: int = 1,
        target_component: int = 1,
        timeout_s: float = 0.4,
        retries: int = 12,
        in_flight: int = 16,
        burst: bool = True,
    ) -> None:
        self.link, self.sysid, self.compid = link, target_system, target_component
        self.timeout_s, self.retries, self.in_flight, self.burst = timeout_s, retries, in_flight, burst
        # a random start: a vehicle replays its cached reply to a request whose seq (and
        # session and opcode) repeat the last one's, and every new client starting at 1
        # would be answered with the previous client's last reply (a failed open's NAK)
        self._seq = secrets.randbelow(0x8000)
        self.sessions_reset = 0  # how often a stale session had to be cleared to open
        self._lock = threading.Lock()
        self.rtt = RttEstimator(timeout_s, 2.0)
        self.requests_sent = 0

    # -- wire ------------------------------------------------------------------------------
    def _next_seq(self) -> int:
        with self._lock:
            self._seq = (self._seq + 1) & 0xFFFF
            return self._seq

    def _saw_reply(self, seq: int) -> None:
        """Carry on from the vehicle's numbering: a burst's replies count up from the
        request's seq, and a request that reused one of those numbers would be taken for a
        repeat of an old request (ArduPilot then replays its cached reply)."""
        with self._lock:
            if 0 < (seq - self._seq) & 0xFFFF < 0x8000:
                self._seq = seq

    def _send(
        self, seq: int, session: int, opcode: int, offset: int = 0, data: bytes = b"", size=None
    ) -> None:
        payload = encode(seq, session, opcode, offset, data, size)
        self.link.send(self.link.mav.file_transfer_protocol_encode(0, self.sysid, self.compid, payload))
        self.requests_sent += 1

    def _mine(self, msg) -> bool:
        return msg.get_srcSystem() == self.sysid and getattr(msg, "target_system", 0) in (
            0,
            self.link.mav.srcSystem,
        )

    def request(
        self, opcode: int, session: int = 0, offset: int = 0, data: bytes = b"", size=None
    ) -> FtpReply:
        """One request, retried until its reply (ACK or NAK) arrives. A retry repeats the
        sequence number, as the spec asks, so a vehicle whose reply was lost resends it
        instead of carrying the request out again (an open of an open file fails)."""
        sub = self.link.subscribe({"FILE_TRANSFER_PROTOCOL"})
        try:
            seq = self._next_seq()
            for _ in range(self.retries + 1):
                self._send(seq, session, opcode, offset, data, size)
                deadline = time.monotonic() + self.timeout_s
                while (left := deadline - time.monotonic()) > 0:
                    msg = sub.get(left)
                    if msg is None or not self._mine(msg):
                        continue
                    r = decode(msg.payload)
                    if (
                        r.req_opcode == opcode
                        and r.seq == (seq + 1) & 0xFFFF
                        and r.opcode in (OP_ACK, OP_NAK)
                    ):
                        self._saw_reply(r.seq)
                        return r
            raise FtpError(f"no FTP reply to opcode {opcode} after {self.retries + 1} tries")
        finally:
            self.link.unsubscribe(sub)

    def _ok(self, r: FtpReply, what: str) -> FtpReply:
        if r.opcode == OP_NAK:
            raise FtpError(f"{what}: {NAK_NAMES.get(r.nak, r.nak)}")
        return r

    def _open_ro(self, remote: str) -> FtpReply:
        """Open ``remote`` for reading. A vehicle that refuses because a session is already
        open (another GCS's, or ours from a run that died mid-download: ArduPilot keeps one
        file open and answers "failed" or "invalid session" until it is closed) has its
        sessions reset, as the spec allows, and is asked once more."""
        r = self.request(OP_OPEN_RO, data=remote.encode())
        if r.opcode == OP_NAK and r.nak in STALE_SESSION_NAKS:
            self._ok(self.request(OP_RESET), "reset sessions")
            self.sessions_reset += 1
            r = self.request(OP_OPEN_RO, data=remote.encode())
        return self._ok(r, f"open {remote}")

    # -- operations ----------------------------------------------------------------------------
    def list_dir(self, path: str) -> list[DirEntry]:
        out: list[DirEntry] = []
        while True:
            r = self.request(OP_LIST, offset=len(out), data=path.encode())
            if r.opcode == OP_NAK:
                if r.nak == NAK_EOF:
                    return out
                raise FtpError(f"list {path}: {NAK_NAMES.get(r.nak, r.nak)}")
            entries = [e for e in r.data.split(b"\0") if e]
            if not entries:
                return out
            for e in entries:
                kind, rest = e[:1], e[1:].decode(errors="replace")
                if kind == b"F":
                    name, _, size = rest.partition("\t")
                    out.append(DirEntry(name, False, int(size or 0)))
                elif kind == b"D":
                    out.append(DirEntry(rest, True, 0))
                else:  # 'S': skipped entry; it still counts for the offset
                    out.append(DirEntry(rest, False, -1))

    def crc32(self, path: str) -> int:
        r = self._ok(self.request(OP_CRC32, data=path.encode()), f"crc32 {path}")
        return struct.unpack_from("<I", r.data.ljust(4, b"\0"))[0]

    def download(
        self,
        remote: str,
        local_dir: str | Path,
        progress: Callable[[int, int], None] | None = None,
        cancel: threading.Event | None = None,
        verify_crc: bool = True,
        resume: bool = True,
    ) -> Path:
        """``remote`` into ``local_dir`` under a safe name; returns the file written. What
        comes from a vehicle (a scan, a log) is flight data: files 0600, folders made 0700."""
        local_dir = private_folder(local_dir)
        target = local_dir / safe_local_name(remote)
        part = target.with_name(target.name + ".part")
        opened = self._open_ro(remote)
        session = opened.session
        size = struct.unpack_from("<I", opened.data.ljust(4, b"\0"))[0]
        have = bytearray(size)
        got = bytearray(b"\0" * ((size + DATA_MAX - 1) // DATA_MAX))  # per-chunk flags
        if resume and part.exists():
            prefix = part.read_bytes()[:size]
            n = len(prefix) // DATA_MAX  # whole chunks only: a short last one is read again
            have[: n * DATA_MAX] = prefix[: n * DATA_MAX]
            got[:n] = b"\1" * n
        try:
            self._fetch(session, size, have, got, progress, cancel)
        except BaseException:
            done = got.find(b"\0")
            write_private_bytes(part, bytes(have[: (len(got) if done < 0 else done) * DATA_MAX]))
            raise
        finally:
            with contextlib.suppress(FtpError):  # the session times out on the vehicle anyway
                self.request(OP_TERMINATE, session=session)
        data = bytes(have)
        if verify_crc:
            remote_crc = self.crc32(remote)
            if remote_crc != ftp_crc32(data):
                write_private_bytes(part, data)
                raise FtpError(
                    f"{remote}: CRC32 mismatch (vehicle {remote_crc:08x}, received {ftp_crc32(data):08x})"
                )
        write_bytes_atomic(target, data, private=True)
        part.unlink(missing_ok=True)
        return target

    def _fetch(self, session, size, have, got, progress, cancel) -> None:
        chunks = len(got)
        if chunks == 0:
            return
        sub = self.link.subscribe({"FILE_TRANSFER_PROTOCOL"})

        def store(r: FtpReply) -> None:
            if r.opcode == OP_ACK and r.size and r.offset % DATA_MAX == 0 and r.offset < size:
                k = r.offset // DATA_MAX
                if not got[k]:
                    have[r.offset : r.offset + r.size] = r.data[: size - r.offset]
                    got[k] = 1

        last_tick = time.monotonic()

        def tick() -> None:  # progress at least every TICK_S, so a caller's watch runs in stalls too
            nonlocal last_tick
            now = time.monotonic()
            if progress is not None and now - last_tick >= TICK_S:
                last_tick = now
                progress(min(got.count(1) * DATA_MAX, size), size)

        try:
            stalled = 0
            while got.find(b"\0") >= 0:
                if cancel is not None and cancel.is_set():
                    raise FtpCancelled("download cancelled")
                before = got.count(1)
                long_run = _first_long_run(got, 4 * self.in_flight) if self.burst else None
                if long_run is not None:
                    # a long missing stretch is burst; the few chunks a lossy burst dropped
                    # wait for the end: read one by one they would also pull in the rest
                    # of the file at the windowed-read rate (5 % loss had cost 5x)
                    self._burst(sub, session, long_run * DATA_MAX, store, got, tick)
                else:
                    self._read_gaps(sub, session, store, got, size, tick)
                if progress is not None:
                    progress(min(got.count(1) * DATA_MAX, size), size)
                stalled = stalled + 1 if got.count(1) == before else 0
                if stalled > self.retries:
                    raise FtpError(f"download stalled at {got.count(1) * DATA_MAX} of {size} bytes")
        finally:
            self.link.unsubscribe(sub)

    def _burst(self, sub, session, offset, store, got, tick=lambda: None) -> None:
        seq = self._next_seq()
        self._send(seq, session, OP_BURST, offset, size=DATA_MAX)
        last = time.monotonic()
        while time.monotonic() - last < self.timeout_s:
            tick()
            msg = sub.get(max(min(self.timeout_s - (time.monotonic() - last), TICK_S), 0.0))
            if msg is None:
                continue  # (the loop ends once timeout_s has passed without a reply)
            if not self._mine(msg):
                continue
            r = decode(msg.payload)
            if r.req_opcode not in (OP_BURST, OP_READ) or r.session != session:
                continue
            if not 0 < (r.seq - seq) & 0xFFFF < 0x8000:
                continue  # the tail of an earlier burst the vehicle is still sending
            self._saw_reply(r.seq)
            last = time.monotonic()
            store(r)
            if r.opcode == OP_NAK or r.burst_complete or got.find(b"\0") < 0:
                break

    def _read_gaps(self, sub, session, store, got, size, tick=lambda: None) -> None:
        """ReadFile for every missing chunk through a sliding window: ``in_flight``
        requests outstanding, each resent on its own timeout (from measured round trips,
        Karn's rule), so one lost packet costs one timeout, not a stalled batch. The
        timeout backs off once per round of losses, not once per lost packet, and a chunk
        has ``READ_TRIES``: at 30 % loss each way, 13 tries and a back-off per packet had
        failed every 1 MB download from ArduCopter SITL; now 21 s. (A window that halves on
        loss, as TCP's, made 10 % loss three times slower: a radio loses packets to noise,
        not to congestion the window causes.)"""
        todo = [k for k in range(len(got)) if not got[k]]
        pending: dict[int, tuple[int, float, bool]] = {}  # reply seq -> (chunk, sent at, first try)
        tries: dict[int, int] = {}
        idle_since = time.monotonic()
        while todo or pending:
            while todo and len(pending) < self.in_flight:
                k = todo.pop(0)
                if got[k]:
                    continue
                seq = self._next_seq()
                tries[k] = tries.get(k, 0) + 1
                if tries[k] > READ_TRIES:
                    raise FtpError(f"no reply for bytes {k * DATA_MAX}.. after {READ_TRIES} tries")
                pending[(seq + 1) & 0xFFFF] = (k, time.monotonic(), tries[k] == 1)
                self._send(seq, session, OP_READ, k * DATA_MAX, size=min(DATA_MAX, size - k * DATA_MAX))
            timeout = self.rtt.timeout_for(self.timeout_s, 2.0)
            oldest = min((t for _, t, _ in pending.values()), default=time.monotonic())
            tick()
            msg = sub.get(min(max(oldest + timeout - time.monotonic(), 0.0), TICK_S))
            now = time.monotonic()
            if msg is not None and self._mine(msg):
                r = decode(msg.payload)
                hit = pending.pop(r.seq, None) if r.req_opcode == OP_READ else None
                if hit is not None:
                    k, sent, first = hit
                    if first:
                        self.rtt.sample(now - sent)
                    store(r)
                    idle_since = now
            expired = False
            for seq_, (k, sent, _) in list(pending.items()):  # expired: back in the queue
                if now - sent > timeout:
                    pending.pop(seq_)
                    expired = True
                    if not got[k]:
                        todo.insert(0, k)
            if expired:  # one back-off per round of losses, not per packet
                self.rtt.on_timeout()
            if now - idle_since > 10 * max(timeout, self.timeout_s):
                raise FtpError("the vehicle stopped answering FTP reads")
