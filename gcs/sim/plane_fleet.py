"""Coverage missions uploaded to a fleet of simulated planes, one per UAV: what the demo
and the TUI both do to show a plan reaching vehicles of both autopilots. UAVs alternate
ArduPilot and PX4 (so each plan meets both conventions) and take system ids from
``FIRST_SYSTEM_ID`` (1 is the perch-and-stare copter)."""

from __future__ import annotations

from collections.abc import Callable

from gcs.mock_links import FaultModel
from gcs.sim.config import SimConfig
from gcs.sim.in_process import start_simulated
from missions.airframe import Airframe
from missions.autopilot import Autopilot
from planning.city.model import City

FIRST_SYSTEM_ID = 2


def fleet_autopilot(uav_index: int) -> Autopilot:
    return Autopilot.PX4 if uav_index % 2 else Autopilot.ARDUPILOT


def upload_to_simulated_planes(
    city: City,
    missions: list[dict],
    faults: Callable[[int], FaultModel | None] = lambda _i: None,
    on_uploaded: Callable[[dict], None] | None = None,
) -> list[dict]:
    """Each UAV's mission and fence (``missions.builders.coverage_missions(...).per_uav``),
    uploaded and verified on its own simulated plane, stopped after. ``faults(i)``: the
    link's faults for UAV i. One dict per transfer, also passed to ``on_uploaded``."""
    uploads = []
    for i, m in enumerate(missions):
        config = SimConfig(vehicle=Airframe.PLANE, autopilot=fleet_autopilot(i))
        system_id = FIRST_SYSTEM_ID + i
        with start_simulated(city, config, faults(i), system_id=system_id) as s:
            for kind in ("mission", "fence"):
                r = s.vehicle.upload(m[kind])
                done = {
                    "uav": i + 1,
                    "system_id": system_id,
                    "autopilot": config.autopilot,
                    "type": kind,
                    "items": r.items,
                    "verified": r.verified,
                    "seconds": round(r.seconds, 2),
                    "retries": r.retries,
                }
                uploads.append(done)
                if on_uploaded is not None:
                    on_uploaded(done)
    return uploads
