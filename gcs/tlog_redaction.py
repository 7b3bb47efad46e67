"""SETUP_SIGNING without its secret: what a telemetry log records in place of the message.

SETUP_SIGNING carries the 32-byte key in clear. A log that kept it would let anyone who
reads the file sign commands to the vehicle, so the packet is rebuilt by pymavlink with
the key zeroed (the timestamp and targets kept: they say when and to whom the key was
given) and without its signature, which the changed payload would no longer match.
"""

from __future__ import annotations

from gcs.mavlink import mavlink, message_id

SETUP_SIGNING_ID = mavlink.MAVLINK_MSG_ID_SETUP_SIGNING  # 256: MAVLink 2 only
NOTE = b"Vantage: SETUP_SIGNING logged with its key zeroed"


def redact_signing_key(packet: bytes) -> bytes | None:
    """The packet with its key zeroed if it is a SETUP_SIGNING, else None (keep it as it is).
    A SETUP_SIGNING that cannot be parsed is recorded as an empty SETUP_SIGNING: never as
    it came."""
    if message_id(packet) != SETUP_SIGNING_ID:  # MAVLink 1 cannot carry message 256
        return None
    parser = mavlink.MAVLink(None)
    parser.robust_parsing = True
    try:
        msgs = parser.parse_buffer(packet) or []
    except mavlink.MAVError:
        msgs = []
    msg = next((m for m in msgs if m.get_type() == "SETUP_SIGNING"), None)
    sysid, compid, seq = packet[5], packet[6], packet[4]
    writer = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=compid)
    writer.seq = seq
    zeroed = writer.setup_signing_encode(
        msg.target_system if msg else 0,
        msg.target_component if msg else 0,
        bytes(32),
        msg.initial_timestamp if msg else 0,
    )
    return bytes(zeroed.pack(writer))


def redaction_note(gcs_system_id: int) -> bytes:
    """A STATUSTEXT from the ground station that says, in the log itself, what was done."""
    writer = mavlink.MAVLink(None, srcSystem=gcs_system_id, srcComponent=mavlink.MAV_COMP_ID_MISSIONPLANNER)
    return bytes(writer.statustext_encode(mavlink.MAV_SEVERITY_NOTICE, NOTE).pack(writer))
