"""Forwarding against the built-in simulator: another ground station (system 254) hears
the vehicle through Vantage's link and commands it through it, and its acknowledgement
reaches it without being taken by Vantage's own clients."""

from __future__ import annotations

import time

from gcs.link import Link, open_connection
from gcs.mavlink import mavlink, mavutil
from gcs.mock_links import free_udp_port
from gcs.sim.config import SimConfig
from gcs.sim.vehicle import SimVehicle


def test_another_gcs_commands_the_simulator_through_the_link_and_gets_its_own_ack():
    vehicle_port, other_port = free_udp_port(), free_udp_port()
    sim = SimVehicle(
        open_connection(f"udpout:127.0.0.1:{vehicle_port}", system_id=1, component_id=1), None, SimConfig()
    ).start()
    other = mavutil.mavlink_connection(
        f"udpin:127.0.0.1:{other_port}", source_system=254, source_component=190
    )
    try:
        with Link.open(
            f"udpin:127.0.0.1:{vehicle_port}", forward_urls=[f"udpout:127.0.0.1:{other_port}"]
        ) as link:
            link.wait_vehicle(10.0)
            acks = link.subscribe({"COMMAND_ACK"})
            assert other.wait_heartbeat(timeout=5) is not None  # the vehicle, forwarded
            deadline, ack = time.monotonic() + 10, None
            while ack is None and time.monotonic() < deadline:
                other.mav.command_long_send(
                    1, 1, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0
                )
                ack = other.recv_match(type="COMMAND_ACK", timeout=1)
            ours = acks.get(0.5)
            assert link.rx_for_others > 0
    finally:
        other.close()
        sim.stop()
    assert ack is not None and ack.target_system == 254 and sim.armed  # armed by the other GCS
    assert ours is None  # its ACK was not handed to Vantage's clients
