"""The vehicle side of MAVLink FTP (https://mavlink.io/en/services/ftp.html), read-only.

Serves one directory: ListDirectory, OpenFileRO, ReadFile, BurstReadFile, CalcFileCRC32,
TerminateSession and ResetSessions; the writing opcodes are refused with FileProtected.
A path can never leave the served directory (``..`` and links out are refused). A
request repeated with the same sequence number gets the same reply again, as the spec
asks, so a lost reply costs one retry and no side effect. Bursts are paced at
``bytes_per_s`` as a radio would pace them; with PX4 conventions a burst stops after
about 35 KB and the requested packet size is ignored, as PX4 does; ArduPilot honours
the size, bursts to the end of the file and ends with a NAK end-of-file.
"""

from __future__ import annotations

import struct
import time
from dataclasses import dataclass
from pathlib import Path

from gcs.conventions import Autopilot
from gcs.ftp import (
    DATA_MAX,
    HEADER,
    NAK_EOF,
    OP_ACK,
    OP_BURST,
    OP_CRC32,
    OP_LIST,
    OP_NAK,
    OP_OPEN_RO,
    OP_READ,
    OP_RESET,
    OP_TERMINATE,
    ftp_crc32,
)

NAK_FAIL, NAK_INVALID_SESSION, NAK_NO_SESSIONS, NAK_UNKNOWN = 1, 4, 5, 7
NAK_PROTECTED, NAK_NOT_FOUND = 9, 10
WRITE_OPCODES = {6, 7, 8, 9, 10, 11, 12, 13}  # create, write, remove, mkdir, rmdir, open WO, truncate, rename
MAX_SESSIONS = 4
PX4_BURST_BYTES = 35 * 1024


@dataclass
class _Burst:
    session: int
    offset: int
    end: int
    chunk: int
    seq: int
    target: tuple[int, int]


class FtpServer:
    def __init__(
        self,
        conn,
        root: str | Path,
        conventions: Autopilot = Autopilot.ARDUPILOT,
        bytes_per_s: float = 400_000.0,
    ) -> None:
        self.conn, self.root = conn, Path(root).resolve()
        self.conventions, self.bytes_per_s = conventions, bytes_per_s
        self.sessions: dict[int, bytes] = {}
        self._last: dict[tuple[int, int], tuple[tuple[int, int, int], bytes]] = {}
        self._burst: _Burst | None = None
        self._budget = 0.0
        self._budget_at = time.monotonic()
        self.requests = 0
        self.replayed = 0  # repeated requests answered from the cache (tests read it)

    # --- incoming -------------------------------------------------------------------------
    def handle(self, msg) -> bool:
        if msg.get_type() != "FILE_TRANSFER_PROTOCOL":
            return False
        me = self.conn.mav
        if msg.target_system not in (0, me.srcSystem) or msg.target_component not in (0, me.srcComponent):
            return True
        raw = bytes(msg.payload)
        seq, session, opcode, size, _req, _burst, _pad, offset = HEADER.unpack_from(raw)
        data = raw[HEADER.size : HEADER.size + min(size, DATA_MAX)]
        target = (msg.get_srcSystem(), msg.get_srcComponent())
        self.requests += 1
        last = self._last.get(target)
        # a repeat of the same request (seq, session, opcode: what ArduPilot compares) gets
        # the cached reply; a new session's request that happens to reuse a seq does not
        if last is not None and last[0] == (seq, session, opcode) and opcode != OP_BURST:
            self.replayed += 1
            self._send(target, last[1])
            return True
        reply = self._reply(seq, session, opcode, size, offset, data, target)
        if reply is not None:
            self._last[target] = ((seq, session, opcode), reply)
            self._send(target, reply)
        return True

    def tick(self) -> None:
        """Send the next packets of a running burst, as the pacing allows."""
        b = self._burst
        now = time.monotonic()
        self._budget = min(self._budget + (now - self._budget_at) * self.bytes_per_s, 64 * DATA_MAX)
        self._budget_at = now
        while b is not None and self._budget >= b.chunk:
            content = self.sessions.get(b.session)
            if content is None:
                self._burst = None
                return
            piece = content[b.offset : b.offset + b.chunk]
            last = b.offset + len(piece) >= b.end
            b.seq += 1
            self._send(
                b.target,
                self._packet(b.seq, b.session, OP_ACK, OP_BURST, b.offset, piece, burst_complete=last),
            )
            self._budget -= len(piece)
            b.offset += len(piece)
            if last or not piece:
                self._burst = None
                if self.conventions == Autopilot.ARDUPILOT and b.end >= len(content):
                    # ArduPilot reads on past the last byte and says so with a NAK end-of-file
                    b.seq += 1
                    self._send(b.target, self._nak(b.seq, b.session, OP_BURST, NAK_EOF, b.offset))
                return

    # --- replies ---------------------------------------------------------------------------
    def _reply(self, seq, session, opcode, size, offset, data, target) -> bytes | None:
        rseq = seq + 1
        if opcode == OP_RESET:
            self.sessions.clear()
            self._burst = None
            return self._packet(rseq, 0, OP_ACK, opcode)
        if opcode == OP_TERMINATE:
            if session not in self.sessions:
                return self._nak(rseq, session, opcode, NAK_INVALID_SESSION)
            del self.sessions[session]
            if self._burst is not None and self._burst.session == session:
                self._burst = None
            return self._packet(rseq, session, OP_ACK, opcode)
        if opcode in WRITE_OPCODES:
            return self._nak(rseq, session, opcode, NAK_PROTECTED)
        if opcode == OP_LIST:
            return self._list(rseq, self._path(data), offset)
        if opcode == OP_OPEN_RO:
            path = self._path(data)
            if path is None or not path.is_file():
                return self._nak(rseq, 0, opcode, NAK_NOT_FOUND)
            if self.conventions == Autopilot.ARDUPILOT:
                # ArduPilot keeps the session the request names, one open file in each
                if session in self.sessions:
                    return self._nak(rseq, session, opcode, NAK_FAIL)
                sid = session
            elif len(self.sessions) >= MAX_SESSIONS:
                return self._nak(rseq, 0, opcode, NAK_NO_SESSIONS)
            else:
                sid = next(i for i in range(MAX_SESSIONS) if i not in self.sessions)
            self.sessions[sid] = path.read_bytes()
            return self._packet(rseq, sid, OP_ACK, opcode, 0, struct.pack("<I", len(self.sessions[sid])))
        if opcode == OP_CRC32:
            path = self._path(data)
            if path is None or not path.is_file():
                return self._nak(rseq, 0, opcode, NAK_NOT_FOUND)
            return self._packet(rseq, 0, OP_ACK, opcode, 0, struct.pack("<I", ftp_crc32(path.read_bytes())))
        if opcode in (OP_READ, OP_BURST):
            content = self.sessions.get(session)
            if content is None:
                return self._nak(rseq, session, opcode, NAK_INVALID_SESSION)
            if offset >= len(content):
                return self._nak(rseq, session, opcode, NAK_EOF, offset)
            chunk = DATA_MAX if self.conventions == Autopilot.PX4 else max(1, min(size or DATA_MAX, DATA_MAX))
            if opcode == OP_READ:
                return self._packet(rseq, session, OP_ACK, opcode, offset, content[offset : offset + chunk])
            end = len(content)
            if self.conventions == Autopilot.PX4:
                end = min(end, offset + PX4_BURST_BYTES)
            self._burst = _Burst(session, offset, end, chunk, seq, target)
            self.tick()
            return None
        return self._nak(rseq, session, opcode, NAK_UNKNOWN)

    def _list(self, rseq: int, path: Path | None, first: int) -> bytes:
        if path is None or not path.is_dir():
            return self._nak(rseq, 0, OP_LIST, NAK_NOT_FOUND)
        entries = []
        for p in sorted(path.iterdir()):
            if p.is_symlink():
                continue
            entries.append(f"D{p.name}".encode() if p.is_dir() else f"F{p.name}\t{p.stat().st_size}".encode())
        if first >= len(entries):
            return self._nak(rseq, 0, OP_LIST, NAK_EOF)
        out = b""
        for e in entries[first:]:
            if len(out) + len(e) + 1 > DATA_MAX:
                break
            out += e + b"\0"
        return self._packet(rseq, 0, OP_ACK, OP_LIST, first, out)

    def _path(self, data: bytes) -> Path | None:
        """The served file a request names, or None if it would leave the served directory."""
        name = data.split(b"\0", 1)[0].decode("utf-8", "replace").strip()
        name = name.removeprefix("@").lstrip("/")
        path = (self.root / name).resolve()
        if path != self.root and self.root not in path.parents:
            return None
        return path

    @staticmethod
    def _packet(seq, session, opcode, req_opcode, offset=0, data=b"", burst_complete=False) -> bytes:
        return (
            HEADER.pack(seq & 0xFFFF, session, opcode, len(data), req_opcode, int(burst_complete), 0, offset)
            + data
        )

    def _nak(self, seq, session, req_opcode, code, offset=0) -> bytes:
        """A NAK keeps the request's offset, as ArduPilot's replies (built on the request) do."""
        return self._packet(seq, session, OP_NAK, req_opcode, offset, bytes([code]))

    def _send(self, target: tuple[int, int], payload: bytes) -> None:
        self.conn.mav.file_transfer_protocol_send(0, target[0], target[1], payload.ljust(251, b"\0"))
