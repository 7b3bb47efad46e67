"""MAVLink 2 signing on real ArduCopter 4.0.7 SITL: ``vantage signing setup`` gives it the
key, after which it signs its messages, Vantage's signed commands work, and an unsigned
GCS's ARM is dropped unanswered on SERIAL1. SERIAL0 lets unsigned commands through
(ArduPilot treats channel 0 as its USB port), which the last assertion pins down, and
which ``signing setup`` itself finds and says (its probe: ``gcs.signing_probe``). No file
the sessions wrote holds the key."""

from __future__ import annotations

import contextlib
import json

import pytest

from gcs.cli import main
from gcs.commands import CommandClient, CommandError
from gcs.link import Link, NoVehicleError
from gcs.mavlink import mavlink
from gcs.signing import read_signing_key, write_signing_key
from gcs.sitl import Sitl
from tests.conftest import require_sitl


@pytest.fixture()
def copter_mavlink2_serial1(tmp_path):
    require_sitl("copter")
    # a signature needs MAVLink 2; SERIAL1 is set to it explicitly, as a user would
    parm = tmp_path / "serial1.parm"
    parm.write_text("SERIAL1_PROTOCOL 2\n")
    with Sitl.start("copter", speedup=5, defaults=(parm,)) as sitl:
        sitl.wait_ready()
        yield sitl


def _arm_result(url: str, key: bytes | None) -> str:
    with Link.open(url, signing_key=key) as link:
        # with a wrong key the vehicle's own signed messages do not pass either
        with contextlib.suppress(NoVehicleError):
            link.wait_vehicle(5.0)
        commands = CommandClient(link, 1, 1, timeout_s=0.5, retries=2)
        try:
            # disarm is accepted in any state, so the answer is about signing, not pre-arm checks
            return commands.long(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0.0, 0.0).result_name
        except CommandError as exc:
            return str(exc)


def test_signing_setup_then_unsigned_commands_are_refused(
    copter_mavlink2_serial1, tmp_path, capsys, monkeypatch
):
    sitl = copter_mavlink2_serial1
    monkeypatch.setenv("VANTAGE_LOG_DIR", str(tmp_path / "tlogs"))
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    key_file = write_signing_key(tmp_path / "vehicle.key")
    code = main(["signing", "setup", "--connect", sitl.url, "--key", str(key_file), "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    out = json.loads(captured.out)
    # SERIAL0 takes unsigned commands, and the operator is told so, with the way out
    assert out["ok"] and out["unsigned_commands"] == "accepted"
    assert "ACCEPTS UNSIGNED COMMANDS" in captured.err and "SERIAL1" in captured.err
    # given again on SERIAL1 (the same key), the probe finds that port refuses them
    code = main(["signing", "setup", "--connect", sitl.serial1_url, "--key", str(key_file), "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert json.loads(captured.out)["unsigned_commands"] == "refused"
    key = read_signing_key(key_file)
    # the sessions' logs hold the SETUP_SIGNING messages, never the key
    logs = list((tmp_path / "tlogs").iterdir())
    assert len(logs) == 2 and all(p.stat().st_mode & 0o777 == 0o600 for p in logs)
    needles = (key, key.hex().encode())
    holding = [p for p in tmp_path.rglob("*") if p.is_file() and any(n in p.read_bytes() for n in needles)]
    assert holding == [key_file]

    assert _arm_result(sitl.serial1_url, key) == "MAV_RESULT_ACCEPTED"
    assert "no COMMAND_ACK" in _arm_result(sitl.serial1_url, None)
    # a wrong key is no key
    assert "no COMMAND_ACK" in _arm_result(sitl.serial1_url, bytes(32 * [7]))
    # SERIAL0: ArduPilot's "USB" channel, unsigned still answered
    assert _arm_result(sitl.url, None) == "MAV_RESULT_ACCEPTED"


def test_a_bad_key_file_is_one_clear_line(tmp_path, capsys):
    bad = tmp_path / "k"
    bad.write_text("zz\n")
    bad.chmod(0o600)
    assert main(["signing", "setup", "--connect", "udpin:127.0.0.1:9", "--key", str(bad)]) == 2
    assert "signing key must be 32 bytes" in capsys.readouterr().err
