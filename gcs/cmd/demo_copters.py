"""The copter ``vantage demo`` flies perch and stare with, and the truth it is judged by.

``simulated_copter``: the built-in simulator, in-process on a lossy memory link, GPS-denied
with a drawn drift; its truth is the simulator's own position. ``sitl_copter`` (``--sitl``):
ArduCopter SITL with the LiDAR payload riding along on SERIAL1 (``gcs.payload.rig``); its
truth is SITL's physics (SIMSTATE, recorded by the payload). SITL's world is flat, so there
the landing is judged where the vehicle came down through the roof's height over the zone,
and its touchdown on SITL's ground is reported beside. The GCS never reads either truth.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

DEMO_DRIFT_SEED = 1


@dataclass
class DemoCopter:
    vehicle: object  # gcs.vehicle.Vehicle
    flown_by: str
    drift: Callable[[], dict]  # the vehicle frame's error: offset_m, yaw_deg
    judge: Callable[[list[float]], dict]  # zone centre (map) -> what the truth says of the landing


def _drift_summary(drift, home: np.ndarray) -> dict:
    """How far the vehicle's frame was off the map at home (``gcs.sim.lidar.Drift``)."""
    offset = np.array([drift.x_m, drift.y_m]) - home[:2]
    return {"offset_m": round(float(np.hypot(*offset)), 2), "yaw_deg": round(drift.yaw_deg, 2)}


def _error_m(truth: np.ndarray, centre: list[float]) -> float:
    return round(float(np.hypot(*(truth[:2] - np.asarray(centre)[:2]))), 3)


@contextlib.contextmanager
def simulated_copter(city, home: np.ndarray, seed: int = DEMO_DRIFT_SEED) -> Iterator[DemoCopter]:
    from gcs.mock_links import FaultModel
    from gcs.sim.config import SimConfig
    from gcs.sim.estimate import DriftParams
    from gcs.sim.in_process import start_simulated

    config = SimConfig(
        speedup=20.0,
        gps_denied=True,
        drift=DriftParams(6.0, 8.0, seed=seed),
        home_map_m=(float(home[0]), float(home[1])),
        gcs_failsafe_s=5.0,  # FS_GCS_ENABLE 1, as a vehicle flown beyond sight must have it
    )
    with start_simulated(city, config, FaultModel(drop=0.02, delay_s=0.002, seed=seed)) as s:

        def drift_now() -> dict:
            return _drift_summary(s.sim.estimate.drift, home)

        def judge(centre: list[float]) -> dict:
            truth = s.sim.true_position_m
            return {
                "landed_true_map_m": np.round(truth, 3).tolist(),
                "landed_error_m": _error_m(truth, centre),
                "landed_on_roof": bool(abs(truth[2] - centre[2]) < 0.1),
                "judged_at": "touchdown (simulator truth)",
            }

        yield DemoCopter(s.vehicle, "the built-in simulator (in-process, 2 % loss)", drift_now, judge)


@contextlib.contextmanager
def sitl_copter(procedure, home: np.ndarray, config=None) -> Iterator[DemoCopter]:
    """``config``: a ``gcs.payload.rig.RigConfig`` (default: the rig's own defaults)."""
    from gcs.firmware_support import firmware_version
    from gcs.payload.rig import RigConfig, SitlRig
    from gcs.sim.lidar import Drift
    from gcs.vehicle import Vehicle

    config = config or RigConfig()
    # heartbeats at 1 Hz of SITL's time: its GCS failsafe counts 5 s of its own time
    with (
        SitlRig.start(procedure, config) as rig,
        Vehicle.connect(rig.url, wait_s=15.0, heartbeat_hz=config.speedup) as vehicle,
    ):
        version = firmware_version(vehicle.link, vehicle.info)
        name = "ArduCopter " + (".".join(map(str, version)) if version else "(version unknown)")
        flown_by = f"{name} SITL (speedup {config.speedup:g}) with the LiDAR payload as component 101"

        def drift_now() -> dict:
            _, scans = rig.record()
            if not scans:
                return {"offset_m": None, "yaw_deg": None}
            return _drift_summary(Drift(**scans[0]["drift"]), home)

        def judge(centre: list[float]) -> dict:
            crossing = rig.roof_crossing(centre[2])
            end = rig.truth_now()
            out = {"judged_at": "the roof's height over the zone (SITL truth; SITL's ground is flat)"}
            if crossing is not None:
                out["landed_true_map_m"] = np.round(crossing, 3).tolist()
                out["landed_error_m"] = _error_m(crossing, centre)
            if end is not None:
                out["touchdown_true_map_m"] = np.round(end.true_map_m, 3).tolist()
                out["touchdown_error_m"] = _error_m(end.true_map_m, centre)
            return out

        yield DemoCopter(vehicle, flown_by, drift_now, judge)
