"""Message signing against the simulator: unsigned and wrong-key commands do not arm it,
signed ones do, and a replayed signed packet is rejected and counted as a replay."""

from __future__ import annotations

import time

import pytest

from gcs.commands import CommandClient, CommandError
from gcs.link import Link
from gcs.mavlink import mavlink
from gcs.mock_links import memory_link_pair
from gcs.sim.config import SimConfig
from gcs.sim.vehicle import SimVehicle
from tests.gcs.sim.conftest import wait_until

KEY = bytes(range(32))
OTHER = bytes(range(1, 33))


def quick(client: CommandClient) -> CommandClient:
    client.timeout_s, client.retries = 0.3, 1
    return client


@pytest.mark.parametrize("gcs_key", [None, OTHER], ids=["unsigned", "wrong-key"])
def test_unsigned_or_wrongly_signed_commands_do_not_arm(gcs_key):
    gcs_end, vehicle_end = memory_link_pair()
    if gcs_key is not None:
        gcs_end.setup_signing(gcs_key, sign_outgoing=True)
    sim = SimVehicle(vehicle_end, None, SimConfig(), signing_key=KEY).start()
    link = Link(gcs_end)
    try:
        time.sleep(1.2)  # a heartbeat or two of the vehicle's
        hint = "has no key: pass --signing-key" if gcs_key is None else "the vehicle has another key"
        with pytest.raises(CommandError, match=f"no COMMAND_ACK.*{hint}"):
            quick(CommandClient(link, 1, 1)).arm()
        time.sleep(0.2)
        assert not sim.armed
        counts = sim.gate.counts
        rejected = counts.unsigned if gcs_key is None else counts.bad_signature
        assert rejected >= 2  # the command and its retry (and the GCS's heartbeats)
        assert counts.accepted == 0
    finally:
        link.close()
        sim.stop()


def test_signed_command_arms_and_a_replay_is_rejected():
    gcs_end, vehicle_end = memory_link_pair()
    sent: list[bytes] = []
    write = gcs_end.write

    def recording_write(buf):  # what a radio eavesdropper would record
        sent.append(bytes(buf))
        write(buf)

    gcs_end.write = recording_write
    gcs_end.setup_signing(KEY, sign_outgoing=True)
    sim = SimVehicle(vehicle_end, None, SimConfig(), signing_key=KEY).start()
    link = Link(gcs_end, heartbeat_hz=0)
    try:
        info = link.wait_vehicle(5)
        commands = quick(CommandClient(link, info.system_id, info.component_id))
        sent.clear()
        commands.arm()
        wait_until(lambda: sim.armed, 2, "arming")
        arm_packet = next(b for b in sent if b[7:10] == (76).to_bytes(3, "little"))  # COMMAND_LONG
        commands.disarm()
        wait_until(lambda: not sim.armed, 2, "disarming")
        before = sim.gate.counts.replayed
        gcs_end.write(arm_packet)  # the recorded, validly signed ARM, sent again
        time.sleep(0.3)
        assert not sim.armed
        assert sim.gate.counts.replayed == before + 1
        assert sim.gate.counts.accepted >= 2
        commands.arm()  # a fresh signed command still works after the replay
        wait_until(lambda: sim.armed, 2, "arming again")
    finally:
        link.close()
        sim.stop()


def test_radio_status_may_come_unsigned():
    gcs_end, vehicle_end = memory_link_pair()
    sim = SimVehicle(vehicle_end, None, SimConfig(), signing_key=KEY).start()
    try:
        gcs_end.mav.radio_status_send(200, 180, 50, 10, 10, 0, 0)
        gcs_end.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        wait_until(lambda: sim.rejected_by_signing == 1, 2, "the unsigned heartbeat's rejection")
        assert sim.gate.counts.unsigned == 1  # the heartbeat; the radio's status passed
    finally:
        sim.stop()
