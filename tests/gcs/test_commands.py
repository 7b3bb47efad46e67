"""Commands with acknowledgement against MAVSDK's ActionServer (an independent vehicle side):
accepted, refused with the result in words, and retried through loss."""

from __future__ import annotations

import pytest

from gcs.commands import CommandClient, CommandError
from gcs.link import Link
from gcs.mock_links import FaultModel, UdpRelay


@pytest.fixture
def action_vehicle():
    from mavsdk.plugins.action_server import ActionServer

    from tests.mavsdk_peers import MavsdkVehicle

    vehicle = MavsdkVehicle()
    server = ActionServer(vehicle.mavsdk.server_component())
    vehicle.action_server = server
    yield vehicle
    vehicle.close()


def test_arm_is_acknowledged_and_a_refusal_is_named(action_vehicle):
    server = action_vehicle.action_server
    with Link.open(f"udpout:127.0.0.1:{action_vehicle.port}") as link:
        link.wait_vehicle(10)
        cmd = CommandClient(link, timeout_s=0.5)
        server.set_armable(False, False)
        with pytest.raises(CommandError) as refused:
            cmd.arm()
        assert "COMPONENT_ARM_DISARM" in str(refused.value) and refused.value.result != 0
        server.set_armable(True, True)
        ack = cmd.arm()
        assert ack.result_name.endswith("ACCEPTED")


def test_a_command_is_retried_through_a_lossy_link(action_vehicle):
    action_vehicle.action_server.set_armable(True, True)
    faults = FaultModel(drop=0.4, delay_s=0.01, seed=3)
    with (
        UdpRelay(("127.0.0.1", action_vehicle.port), faults) as relay,
        Link.open(f"udpout:127.0.0.1:{relay.front_port}") as link,
    ):
        link.wait_vehicle(10)
        cmd = CommandClient(link, timeout_s=0.3, retries=12)
        attempts = [cmd.arm().attempts for _ in range(6)]
        assert max(attempts) > 1  # at 40 % loss each way some exchange needed a retry


def test_no_vehicle_means_a_clear_timeout():
    from gcs.mock_links import free_udp_port

    with Link.open(f"udpout:127.0.0.1:{free_udp_port()}") as link:
        cmd = CommandClient(link, timeout_s=0.1, retries=2)
        with pytest.raises(CommandError, match="no COMMAND_ACK"):
            cmd.takeoff(20.0)


def test_keygen_writes_a_private_key_and_never_overwrites(tmp_path, capsys):
    import stat

    from gcs.cli import main
    from gcs.signing import read_signing_key

    key_file = tmp_path / "vehicle.key"
    assert main(["keygen", str(key_file)]) == 0
    assert stat.S_IMODE(key_file.stat().st_mode) == 0o600 and len(read_signing_key(key_file)) == 32
    out = capsys.readouterr().out
    assert key_file.read_text().strip() not in out  # the key itself is never printed
    before = key_file.read_bytes()
    assert main(["keygen", str(key_file)]) == 2 and key_file.read_bytes() == before


def test_a_refusal_that_may_pass_is_told_from_one_for_good():
    """The procedure asks again only for a refusal that may pass (pre-arm checks settling)."""
    from gcs.mavlink import mavlink as m

    assert CommandError("x", m.MAV_RESULT_FAILED).may_pass
    assert CommandError("x", m.MAV_RESULT_TEMPORARILY_REJECTED).may_pass
    assert not CommandError("x", m.MAV_RESULT_DENIED).may_pass
    assert not CommandError("x", m.MAV_RESULT_UNSUPPORTED).may_pass
    assert not CommandError("no COMMAND_ACK").may_pass


def test_a_refusal_names_the_vehicles_reason(vantage_sim):
    s = vantage_sim()  # the package's own pytest plugin
    with pytest.raises(CommandError) as refused:
        s.vehicle.takeoff(10.0)  # disarmed
    assert refused.value.reason == "Takeoff: not armed"
    assert str(refused.value).endswith("MAV_RESULT_FAILED (the vehicle: Takeoff: not armed)")
