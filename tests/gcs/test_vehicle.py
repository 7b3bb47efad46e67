"""The ``Vehicle`` facade against one MAVSDK vehicle serving actions, missions and files."""

from __future__ import annotations

import time

from gcs.vehicle import Vehicle
from missions.items import Mission, return_to_launch, takeoff, waypoint


def test_vehicle_facade_arms_uploads_and_fetches(tmp_path):
    from mavsdk.plugins.action_server import ActionServer
    from mavsdk.plugins.ftp_server import FtpServer

    from tests.mavsdk_peers import MavsdkVehicle

    (tmp_path / "root").mkdir()
    (tmp_path / "root" / "scan.ply").write_bytes(b"ply\n" + bytes(range(256)) * 40)
    peer = MavsdkVehicle()
    try:
        actions = ActionServer(peer.mavsdk.server_component())
        actions.set_armable(True, True)
        files = FtpServer(peer.mavsdk.server_component())
        files.set_root_dir(str(tmp_path / "root"))
        with Vehicle.connect(f"udpout:127.0.0.1:{peer.port}", wait_s=10) as v:
            assert v.info.system_id == 1
            assert v.arm().result_name.endswith("ACCEPTED")
            mission = Mission(
                (takeoff(1.2841, 103.8515, 20), waypoint(1.2845, 103.8519, 25), return_to_launch())
            )
            sent = v.upload(mission)
            assert sent.items == 3 and sent.protocol == "mission" and sent.seconds > 0
            deadline = time.monotonic() + 5
            while not peer.incoming and time.monotonic() < deadline:
                time.sleep(0.05)
            assert peer.incoming and len(peer.incoming[-1][1].mission_items) == 3
            got = v.download_file("/scan.ply", tmp_path / "dl")
            assert got.read_bytes() == (tmp_path / "root" / "scan.ply").read_bytes()
            assert v.state.link.heartbeat_age_s < 3
    finally:
        peer.close()
