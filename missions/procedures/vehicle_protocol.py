"""The vehicle a procedure drives: what ``gcs.vehicle.Vehicle`` offers, as a Protocol.

``missions`` sits below ``gcs``, so it names what it needs instead of importing it. The
state is the GCS's last view of the vehicle (position in its own local frame, armed,
landed state, link health); commands raise on refusal; ``goto_local`` has no answer
(MAVLink gives none for a setpoint), so procedures watch the state instead.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

from missions.autopilot import Autopilot
from missions.behaviour import Behaviour


class ScanFilesLike(Protocol):
    cloud: Path
    meta: dict


class VehicleLike(Protocol):
    # the behaviour the GCS's own last mode command asked for (None: none yet); optional
    commanded_behaviour: Behaviour | None

    @property
    def state(self) -> Any: ...  # gcs.telemetry.VehicleState: local_ned_m, armed, landed_state, mode, link

    @property
    def autopilot(self) -> Autopilot: ...

    def upload(self, mission, progress=None) -> Any: ...  # raises on failure; ok, verified

    def set_behaviour(self, behaviour: Behaviour) -> Any: ...

    def arm(self, force: bool = False) -> Any: ...

    def mission_start(self) -> Any: ...

    def set_origin(self, lat_deg: float, lon_deg: float, alt_amsl_m: float) -> None: ...

    def goto_local(
        self, north_m: float, east_m: float, down_m: float, yaw_deg: float | None = None
    ) -> None: ...

    def land_local(self, north_m: float, east_m: float) -> Any: ...

    def set_roi(self, lat_deg: float, lon_deg: float, alt_amsl_m: float) -> Any: ...

    def capture_scan(
        self, local_dir: str | Path, timeout_s: float = 60.0, watch: Any = None
    ) -> ScanFilesLike: ...  # ``watch()`` is called while waiting and may raise

    def hold(self) -> Any: ...

    def gcs_failsafe(self) -> Any: ...  # what it does alone on link loss: .describe()

    def return_to_launch(self) -> Any: ...
