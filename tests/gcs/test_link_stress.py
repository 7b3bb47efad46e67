"""The shared link under load, for a minute: two vehicles on one UDP port through a lossy
relay each, mission uploads to both, commands and parameter reads, another ground station
sharing the link through ``--out``, and the heartbeat, all from their own threads.

This is how the heartbeat thread died in one run of eight before one lock owned the
connection: pymavlink's udpin server keeps a set of every peer address it has heard, which
the reader grows while a write iterates it. So a radio bridge that sends from a new port
every half second (as one that reconnects does) rides along, and the set keeps changing.

Asserted: no thread raised, the reader met no fault, every upload verified, and the
heartbeat never went more than twice its period without a beat (measured where it is
sent: a lossy relay drops beats on the way, which is the link's loss, not the GCS's)."""

from __future__ import annotations

import os
import socket
import threading

from gcs.commands import CommandClient
from gcs.link import Link
from gcs.mavlink import mavlink, mavutil
from gcs.mission_transfer import MissionClient
from gcs.mock_links import FaultModel, UdpRelay, free_udp_port
from gcs.params import ParamClient
from gcs.sim.config import SimConfig
from gcs.sim.vehicle import SimVehicle
from gcs.urls import open_connection
from tests.gcs.test_mission_transfer import flight_plan

DURATION_S = float(os.environ.get("VANTAGE_STRESS_S", "60"))
HEARTBEAT_HZ = 2.0


def test_a_minute_of_everything_at_once_on_one_port(monkeypatch):
    raised: list[str] = []
    monkeypatch.setattr(threading, "excepthook", lambda a: raised.append(f"{a.thread.name}: {a.exc_value!r}"))
    gcs_port, peer_port = free_udp_port(), free_udp_port()
    relays = [UdpRelay(("127.0.0.1", gcs_port), FaultModel(drop=0.05, seed=s)) for s in (1, 2)]
    sims = [
        SimVehicle(open_connection(f"udpout:127.0.0.1:{r.front_port}", system_id=sysid, component_id=1), None,
                   SimConfig(seed=sysid)).start()
        for sysid, r in zip((1, 2), relays, strict=True)
    ]  # fmt: skip
    peer = mavutil.mavlink_connection(f"udpin:127.0.0.1:{peer_port}", source_system=254, source_component=190)
    radio = mavlink.MAVLink(None, 51, 68)  # a telemetry radio (MAV_COMP_ID_TELEMETRY_RADIO)
    said: list[str] = []
    link = Link.open(
        f"udpin:127.0.0.1:{gcs_port}",
        heartbeat_hz=HEARTBEAT_HZ,
        forward_urls=[f"udp:127.0.0.1:{peer_port}"],
        notify=said.append,
    )
    stop = threading.Event()
    counts = {"uploads": 0, "commands": 0, "params": 0, "peer": 0}
    failures: list[str] = []

    def guarded(name, body):
        def run():
            try:
                while not stop.is_set():
                    body()
            except Exception as exc:  # any exception here fails the test, with its name
                failures.append(f"{name}: {exc!r}")

        return threading.Thread(target=run, name=name)

    try:
        infos = [link.wait_vehicle(15, sysid) for sysid in (1, 2)]
        missions = [MissionClient(link, i) for i in infos]
        commands = [CommandClient(link, i.system_id, i.component_id) for i in infos]
        params = [ParamClient(link, i) for i in infos]

        def upload(k):
            def body():
                assert missions[k].upload(flight_plan(20, seed=counts["uploads"])).verified
                counts["uploads"] += 1

            return body

        def command():
            for c in commands:
                c.long(mavlink.MAV_CMD_REQUEST_MESSAGE, float(mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION))
                counts["commands"] += 1

        def param():
            for p in params:
                p.get("RTL_ALT")
                counts["params"] += 1

        def new_peer_address():
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
                s.sendto(
                    radio.radio_status_encode(200, 200, 100, 50, 50, 0, 0).pack(radio),
                    ("127.0.0.1", gcs_port),
                )
            stop.wait(0.5)

        def other_gcs():
            peer.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 4)
            peer.mav.command_long_send(1, 1, mavlink.MAV_CMD_REQUEST_MESSAGE, 0, 1, 0, 0, 0, 0, 0, 0)
            while peer.recv_match(blocking=True, timeout=0.05) is not None:
                counts["peer"] += 1

        threads = [guarded(f"upload {k + 1}", upload(k)) for k in (0, 1)]
        threads += [guarded("commands", command), guarded("params", param), guarded("other gcs", other_gcs)]
        threads.append(guarded("radio bridge", new_peer_address))
        for t in threads:
            t.start()
        stop.wait(DURATION_S)
        stop.set()
        for t in threads:
            t.join(timeout=30)
        health = link.heartbeat_health()
    finally:
        stop.set()
        link.close()
        peer.close()
        for s in sims:
            s.stop()
        for r in relays:
            r.stop()
    assert failures == [] and raised == []
    assert link.rx_faults == 0 and said == []
    assert (
        counts["uploads"] >= 4 and counts["commands"] >= 10 and counts["params"] >= 10 and counts["peer"] > 50
    )
    assert health is not None and health.failures == 0 and health.sent >= DURATION_S * HEARTBEAT_HZ * 0.9
    assert health.max_gap_s <= 2 / HEARTBEAT_HZ, health.describe()
