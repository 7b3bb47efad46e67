"""Several vehicles on one link: a command without --target-system names them and picks
none (a fleet's wrong aircraft is not commanded); with it, the one asked for answers."""

from __future__ import annotations

import json

from gcs.cli import main
from gcs.link import open_connection
from gcs.mock_links import free_udp_port
from gcs.sim.config import SimConfig
from gcs.sim.vehicle import SimVehicle


def test_a_command_names_the_vehicles_and_refuses_to_guess(capsys):
    port = free_udp_port()
    sims = [
        SimVehicle(open_connection(f"udpout:127.0.0.1:{port}", system_id=sysid), None, SimConfig()).start()
        for sysid in (3, 4)
    ]
    try:
        url = ["--connect", f"udpin:127.0.0.1:{port}", "--no-tlog"]
        assert main(["param", "show", *url]) == 2
        err = capsys.readouterr().err
        assert "2 vehicles on udpin:127.0.0.1:" in err and "system 3 (ardupilot quadrotor)" in err
        assert "system 4" in err and "pass --target-system N" in err
        assert main(["param", "show", "FENCE_*", *url, "--target-system", "4", "--json"]) == 0
        assert set(json.loads(capsys.readouterr().out)) == {"FENCE_TOTAL", "FENCE_ACTION"}
    finally:
        for s in sims:
            s.stop()


def test_target_component_addresses_another_component_of_the_vehicle():
    import argparse

    from gcs.cmd.connection import add_connection_options, chosen_vehicle
    from gcs.link import Link

    port = free_udp_port()
    sim = SimVehicle(
        open_connection(f"udpout:127.0.0.1:{port}", system_id=5, component_id=1), None, SimConfig()
    ).start()
    try:
        p = argparse.ArgumentParser()
        add_connection_options(p)
        url = f"udpin:127.0.0.1:{port}"
        with Link.open(url, heartbeat_hz=0) as link:
            plain = chosen_vehicle(link, p.parse_args(["--connect", url]))
            camera = chosen_vehicle(link, p.parse_args(["--connect", url, "--target-component", "100"]))
    finally:
        sim.stop()
    assert (plain.system_id, plain.component_id) == (5, 1) and (camera.system_id, camera.component_id) == (
        5,
        100,
    )
