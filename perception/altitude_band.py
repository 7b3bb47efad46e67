"""The altitude band a check took the roofs from, in the cloud's frame, and what it was
measured from (``FilterParams.altitude_reference``): reported with every check, so a user
sees whether the band sat above the scan's ground or in the frame as given."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.params import BandReference, FilterParams
from perception.scan_ground import ScanGround, scan_ground


@dataclass(frozen=True)
class AltitudeBand:
    """The band the roofs were taken from, and what it was measured from."""

    reference: BandReference
    min_m: float  # in the cloud's frame
    max_m: float
    ground: ScanGround | None = None  # the scan's ground, where the band was measured from it

    @classmethod
    def of(cls, xyz: np.ndarray, p: FilterParams) -> AltitudeBand:
        if p.altitude_reference is BandReference.FRAME:
            return cls(p.altitude_reference, p.altitude_min_m, p.altitude_max_m)
        ground = scan_ground(xyz)
        z = ground.z_m if np.isfinite(ground.z_m) else 0.0
        return cls(p.altitude_reference, z + p.altitude_min_m, z + p.altitude_max_m, ground)

    @property
    def ground_z_m(self) -> float:
        return self.ground.z_m if self.ground and np.isfinite(self.ground.z_m) else 0.0

    def describe(self) -> str:
        where = (
            f"above the scan's ground at {self.ground_z_m:.2f} m"
            f" ({self.ground.share:.0%} of its {self.ground.cells} cells near it)"
            if self.ground
            else "in the cloud's frame"
        )
        return f"roofs {self.min_m:.2f}..{self.max_m:.2f} m, {where}"

    def as_dict(self) -> dict:
        out = {"reference": str(self.reference), "min_m": round(self.min_m, 3), "max_m": round(self.max_m, 3)}
        return out | ({"ground": self.ground.as_dict()} if self.ground else {})
