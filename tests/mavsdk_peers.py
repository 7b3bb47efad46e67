"""MAVSDK as an independent peer in tests: a vehicle with MissionRawServer, and a MAVSDK GCS.

MAVSDK's own log goes to stdout by default; it is routed to Python's logging here so
test output stays readable. Every peer is closed by the test that opened it.
"""

from __future__ import annotations

import contextlib
import logging

import mavsdk
from mavsdk import ComponentType, Configuration, Mavsdk
from mavsdk.plugins.mission_raw import MissionRaw
from mavsdk.plugins.mission_raw_server import MissionRawServer

from gcs.mock_links import free_udp_port

_log = logging.getLogger("mavsdk")


def _quiet(level, message, file, line) -> bool:
    _log.debug("%s", message)
    return True  # handled: do not print


mavsdk.log_subscribe(_quiet)


class MavsdkVehicle:
    """MAVSDK in the autopilot role, listening on ``udpin://127.0.0.1:port`` with a MissionRawServer."""

    def __init__(self, port: int | None = None) -> None:
        self.port = port or free_udp_port()
        self.mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.AUTOPILOT))
        result = self.mavsdk.add_any_connection(f"udpin://127.0.0.1:{self.port}")
        if int(result) != 0:
            raise RuntimeError(f"MAVSDK could not listen on {self.port}: {result}")
        self.missions = MissionRawServer(self.mavsdk.server_component())
        self.incoming: list = []
        self.cleared: list = []
        self.missions.subscribe_incoming_mission(lambda r, plan, _u: self.incoming.append((r, plan)))
        self.missions.subscribe_clear_all(lambda t, _u: self.cleared.append(t))

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.mavsdk.destroy()


class MavsdkGcs:
    """MAVSDK in the ground-station role, for its MissionRaw client (uploads, .plan import)."""

    def __init__(self, url: str, timeout_s: float = 10.0) -> None:
        self.mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
        self.mavsdk.add_any_connection(url)
        system = self.mavsdk.first_autopilot(timeout_s)
        if system is None:
            self.close()
            raise RuntimeError(f"MAVSDK GCS found no autopilot on {url}")
        self.system = system
        self.mission_raw = MissionRaw(system)

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.mavsdk.destroy()
