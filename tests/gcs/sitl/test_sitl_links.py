"""Links as ArduPilot SITL offers them: TCP on SERIAL0 (one client at a time; SITL boots on
the first), a second connection after the first closed, UDP with SITL sending
(``--uartA udpclient:``, the other tests' default), and a vehicle that goes away in the
middle of a transfer: one clear line and exit code 5, never a traceback."""

from __future__ import annotations

import json
import threading

import pytest

from gcs.cli import main
from gcs.mock_links import FaultModel, UdpRelay
from gcs.sitl import SerialLink, Sitl
from missions.formats import read_mission_file, write_mission_file
from tests.conftest import require_sitl
from tests.gcs.test_mission_transfer import flight_plan


@pytest.fixture()
def tcp_copter():
    require_sitl("copter")
    with Sitl.start("copter", speedup=5, serial0=SerialLink.TCP) as sitl:
        sitl.wait_ready()
        yield sitl


def test_tcp_serial0_and_a_second_connection_after_the_first_closed(tcp_copter, tmp_path, capsys):
    assert tcp_copter.url.startswith("tcp:")
    plan = tmp_path / "m.plan"
    write_mission_file(plan, {"mission": flight_plan(20)})
    assert main(["mission", "upload", str(plan), "--connect", tcp_copter.url, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["verified"]
    # the readiness check and the upload each held SERIAL0 and closed it; a third client
    got = tmp_path / "got.waypoints"
    assert main(["mission", "download", "--connect", tcp_copter.url, "-o", str(got)]) == 0
    assert len(read_mission_file(got)["mission"]) == 20
    assert tcp_copter.alive()


def test_the_vehicle_going_away_mid_transfer_is_one_clear_line(fresh_sitl_copter, tmp_path, capsys):
    sitl_copter = fresh_sitl_copter
    port = int(sitl_copter.url.rsplit(":", 1)[1])
    plan = tmp_path / "m.plan"
    write_mission_file(plan, {"mission": flight_plan(400)})
    # 40 ms round trips: 400 items take about 16 s, and SITL is stopped 2 s in
    with UdpRelay(("127.0.0.1", port), FaultModel(delay_s=0.02), back_sends=True) as relay:
        threading.Timer(2.0, sitl_copter.stop).start()
        url = f"udpout:127.0.0.1:{relay.front_port}"
        code = main(["mission", "upload", str(plan), "--connect", url, "--json"])
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert code == 5 and out["ok"] is False
    assert "no heartbeat from vehicle 1" in out["error"] and out["seconds"] < 20
    assert "Traceback" not in captured.err
