"""Parameters of a real ArduCopter: the whole list through a lossy link, a set confirmed
by the vehicle's echo, and a save and load round trip through the command line."""

from __future__ import annotations

import json

from gcs.cli import main
from gcs.link import Link
from gcs.mock_links import FaultModel, UdpRelay
from gcs.param_file import read_param_file
from gcs.params import ParamClient


def test_the_whole_list_arrives_through_twenty_percent_loss(sitl_copter):
    port = int(sitl_copter.url.rsplit(":", 1)[1])
    faults = FaultModel(drop=0.2, delay_s=0.005, seed=4)
    with (
        UdpRelay(("127.0.0.1", port), faults, faults, back_sends=True) as relay,
        Link.open(f"udpout:127.0.0.1:{relay.front_port}") as link,
    ):
        client = ParamClient(link, link.wait_vehicle(20.0))
        params = client.fetch_all()
    assert len(params) > 900 and client.retries > 0 and relay.stats["dropped"] > 0
    assert sorted(p.index for p in params.values()) == list(range(len(params)))  # each index once
    assert params["SYSID_THISMAV"].value == 1 and params["SYSID_THISMAV"].is_integer


def test_set_save_and_load_round_trip_through_the_cli(sitl_copter, tmp_path, capsys):
    url = ["--connect", sitl_copter.url, "--no-tlog"]
    assert main(["param", "set", "RTL_ALT", "2750", *url, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["value"] == 2750
    saved = tmp_path / "copter.parm"
    assert main(["param", "save", str(saved), *url]) == 0
    values = read_param_file(saved)
    assert values["RTL_ALT"] == 2750 and len(values) > 900
    # change two values in the file (one as Mission Planner writes it), load it back
    text = (
        saved.read_text()
        .replace("RTL_ALT 2750", "RTL_ALT,3100")
        .replace("WPNAV_SPEED 500", "WPNAV_SPEED 650")
    )
    saved.write_text(text)
    capsys.readouterr()
    assert main(["param", "load", str(saved), *url, "--json"]) == 0
    loaded = json.loads(capsys.readouterr().out)
    assert loaded["changed"] == 2, loaded["names"]
    assert main(["param", "show", "RTL_ALT", *url, "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"RTL_ALT": 3100}
    # a file naming a parameter the vehicle lacks is refused whole: nothing is set
    saved.write_text("RTL_ALT 1500\nNOT_A_PARAM 1\n")
    assert main(["param", "load", str(saved), *url]) == 2
    assert "NOT_A_PARAM" in capsys.readouterr().err
    assert main(["param", "get", "RTL_ALT", *url, "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"RTL_ALT": 3100.0}
