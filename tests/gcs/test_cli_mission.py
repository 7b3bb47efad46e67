"""`vantage mission ...` against MAVSDK's vehicle-side MissionRawServer over UDP."""

from __future__ import annotations

import json

import pytest

from gcs.cli import main
from gcs.mock_links import free_udp_port
from missions.formats import read_mission_file, write_mission_file
from tests.gcs.test_mission_transfer import flight_plan


@pytest.fixture
def vehicle():
    from tests.mavsdk_peers import MavsdkVehicle

    v = MavsdkVehicle()
    yield v
    v.close()


def test_upload_download_clear_show(tmp_path, vehicle, capsys):
    plan = tmp_path / "m.plan"
    write_mission_file(plan, {"mission": flight_plan(30)})
    url = f"udpout:127.0.0.1:{vehicle.port}"
    assert main(["mission", "upload", str(plan), "--connect", url, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ok"] and out["items"] == 30 and out["error"] is None and out["seconds"] > 0
    assert set(out) >= {"ok", "items", "seconds", "retries", "error"}

    got = tmp_path / "got.waypoints"
    assert main(["mission", "download", "--connect", url, "-o", str(got)]) == 0
    assert [i.x for i in read_mission_file(got)["mission"].items] == [i.x for i in flight_plan(30).items]

    assert main(["mission", "show", str(got)]) == 0
    shown = capsys.readouterr().out
    assert "NAV_TAKEOFF" in shown and "DO_JUMP" in shown

    assert main(["mission", "clear", "--connect", url]) == 0
    assert main(["mission", "download", "--connect", url, "-o", str(got), "--json"]) == 0
    assert json.loads(capsys.readouterr().out.splitlines()[-1])["items"] == 0


def test_an_empty_file_is_not_uploaded_unless_asked(tmp_path, vehicle, capsys):
    plan = tmp_path / "empty.plan"
    write_mission_file(plan, {"mission": flight_plan(3).with_items(())})
    url = f"udpout:127.0.0.1:{vehicle.port}"
    assert main(["mission", "upload", str(plan), "--connect", url]) == 2
    assert "would clear the vehicle's mission" in capsys.readouterr().err
    assert not vehicle.incoming, "nothing may reach the vehicle"
    assert main(["mission", "upload", str(plan), "--connect", url, "--allow-empty", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["items"] == 0


def test_a_closed_pipe_ends_quietly(tmp_path):
    import subprocess
    import sys

    plan = tmp_path / "m.plan"
    write_mission_file(plan, {"mission": flight_plan(5000)})  # more than a pipe's buffer holds
    show = subprocess.Popen(
        [sys.executable, "-m", "gcs.cli", "mission", "show", str(plan)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    show.stdout.readline()
    show.stdout.close()  # as `| head -1` does
    _, err = show.communicate(timeout=30)
    assert show.returncode == 141 and b"Traceback" not in err


def test_no_vehicle_exit_code_and_json(tmp_path, capsys):
    plan = tmp_path / "m.plan"
    write_mission_file(plan, {"mission": flight_plan(5)})
    url = f"udpout:127.0.0.1:{free_udp_port()}"
    code = main(["mission", "upload", str(plan), "--connect", url, "--wait-s", "0.5", "--json"])
    assert code == 4
    out = json.loads(capsys.readouterr().out)
    assert out["ok"] is False and "no vehicle heartbeat" in out["error"]


@pytest.mark.parametrize(
    ("argv", "code", "message"),
    [
        (["mission", "show", "/nonexistent.plan"], 2, "mission file not found"),
        (["mission", "upload", "/nonexistent.plan", "--connect", "udpout:127.0.0.1:9"], 2, "not found"),
        (["mission", "clear", "--connect", "bogus"], 2, "not understood"),
        (["mission", "clear", "--connect", "udpout:localhost"], 2, "HOST:PORT"),
    ],
)
def test_bad_input(capsys, argv, code, message):
    assert main(argv) == code
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
