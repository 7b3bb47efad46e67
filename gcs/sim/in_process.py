"""A simulated vehicle and the GCS's ``Vehicle`` for it, in one process, over a memory link.

What tests, ``vantage demo`` and ``vantage tui --sim`` start: no sockets, faults on the
link as asked (``FaultModel``), and one ``close()`` that stops the GCS side, the link
and the simulator, whatever failed on the way.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

from gcs.link import Link
from gcs.mock_links import FaultModel, memory_link_pair
from gcs.sim.config import SimConfig
from gcs.sim.vehicle import SimVehicle
from gcs.vehicle import Vehicle
from planning.city.model import City


@dataclass
class SimSession:
    vehicle: Vehicle
    sim: SimVehicle
    link: Link

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.vehicle.close()
        with contextlib.suppress(Exception):
            self.link.close()
        self.sim.stop()

    def __enter__(self) -> SimSession:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def start_simulated(
    city: City | None,
    config: SimConfig | None = None,
    faults: FaultModel | None = None,
    *,
    system_id: int = 1,
    vehicle_key: bytes | None = None,
    gcs_key: bytes | None = None,
    wait_s: float = 5.0,
    **link_options,
) -> SimSession:
    """Start a simulator and connect to it; ``vehicle_key`` makes it demand signing,
    ``gcs_key`` makes the GCS sign (the two differ in the tests of a wrong key);
    ``link_options`` go to ``Link`` (``heartbeat_hz``, ``notify``)."""
    gcs_end, vehicle_end = memory_link_pair(faults or FaultModel(), vehicle_ids=(system_id, 1))
    sim = SimVehicle(vehicle_end, city, config, signing_key=vehicle_key).start()
    if gcs_key is not None:
        gcs_end.setup_signing(gcs_key, sign_outgoing=True)
    link = Link(gcs_end, name=f"memory:sim{system_id}", **link_options)
    try:
        info = link.wait_vehicle(wait_s, system_id)
        return SimSession(Vehicle(link, info), sim, link)
    except BaseException:
        link.close()
        sim.stop()
        raise
