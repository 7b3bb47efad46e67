"""Message signing on the vehicle side: what the simulator accepts, and what it counts.

pymavlink checks every incoming signature once a key is set (the SHA-256 signature of
MAVLink 2 and the per-stream timestamp that must always grow). A message that fails
arrives as BAD_DATA "Invalid signature"; the gate tells the three cases apart for the
operator: unsigned, badly signed (a wrong key or a tampered packet) and replayed (the
exact signature of a packet already accepted, which the timestamp check refused). Only
RADIO_STATUS may come unsigned, as ArduPilot allows (radios cannot sign), unless the
simulator plays ArduPilot's SERIAL0 (``accepts_unsigned``), which takes everything
unsigned or wrongly signed.

A pymavlink quirk noted here: it records a stream's timestamp before comparing the
signature, so a forged packet with a future timestamp can make the stream's next
genuine packets look old. ArduPilot checks the signature first.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

from gcs.mavlink import mavlink

REMEMBERED_SIGNATURES = 4096


@dataclass
class SigningCounts:
    accepted: int = 0
    unsigned: int = 0
    bad_signature: int = 0
    replayed: int = 0

    def as_dict(self) -> dict[str, int]:
        return dict(vars(self))


class SigningGate:
    def __init__(self, conn, key: bytes, accepts_unsigned: bool = False) -> None:
        self.accepts_unsigned = accepts_unsigned
        conn.setup_signing(key, sign_outgoing=True, allow_unsigned_callback=self._allow_unsigned)
        self.conn = conn
        self.counts = SigningCounts()
        self._seen: OrderedDict[bytes, None] = OrderedDict()

    def _allow_unsigned(self, _mav, msg_id: int) -> bool:
        return self.accepts_unsigned or msg_id == mavlink.MAVLINK_MSG_ID_RADIO_STATUS

    def accepted(self, msg) -> None:
        """Note a message that passed (its timestamp and signature identify a replay)."""
        if not getattr(msg, "_signed", False):
            return
        self.counts.accepted += 1
        self._seen[bytes(msg.get_msgbuf()[-12:])] = None
        if len(self._seen) > REMEMBERED_SIGNATURES:
            self._seen.popitem(last=False)

    def rejected(self, bad) -> bool:
        """Count a BAD_DATA message if signing refused it; False if it was another fault."""
        if getattr(bad, "reason", "") != "Invalid signature":
            return False
        data = bytes(bad.data)
        signed = len(data) > 13 and data[0] == 0xFD and data[2] & 0x01
        if not signed:
            self.counts.unsigned += 1
        elif data[-12:] in self._seen:
            self.counts.replayed += 1
        else:
            self.counts.bad_signature += 1
        return True
