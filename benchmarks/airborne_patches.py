"""Patches of the real AHN3 airborne LiDAR of Delft the way a user has them: a patch of
25-30 m radius (20,000-35,000 points) around a random point on a roof of the surveyed
strip, turned and shifted into a vehicle frame by a drift, with a prior up to 10 m off and
no sensor position (an airborne survey has no hover). Shared by the accuracy and the
speed benchmark, so both run on the same patches."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely

from gcs.sim.lidar import Drift
from perception.cloud import read_cloud
from planning.city import load_city
from planning.city.model import City
from planning.geo import ProjectedToLocal, wrap_deg

DATA = Path(__file__).resolve().parents[1] / "data"
DELFT_MAPS = {
    "lod1": DATA / "city3d" / "delft_3dfier_lod1.city.json",
    "bgt": DATA / "city3d" / "delft_bgt_buildings.geojson",
}
# the BGT footprints are wall lines and the roofs overhang them; the median overhang on
# the block's own LiDAR (scripts/measure_overhang.py) is 0.27 m (0.27 and 0.24 m on its
# halves). The LoD1 model is the same footprints lifted to roof heights.
DELFT_OVERHANG_M = 0.27
RADIUS_M = (25.0, 30.0)
POINTS = (20_000, 35_000)
ROOF_INSET_M = 1.0


@dataclass(frozen=True)
class AirborneScene:
    city: City
    roofs: list  # shapely polygons (local frame) of the roofs inside the strip, inset
    xyz_local: np.ndarray  # the strip's points in the map's local frame

    @classmethod
    def load(cls, map_name: str) -> AirborneScene:
        city = load_city(DELFT_MAPS[map_name])
        cloud = read_cloud(DATA / "lidar" / "delft_ahn3_cropped_2.laz")
        xyz = ProjectedToLocal("EPSG:28992", frame=city.frame).to_local(*cloud.xyz.T)
        strip = shapely.box(*xyz[:, :2].min(axis=0), *xyz[:, :2].max(axis=0))
        roofs = [b.footprint.intersection(strip).buffer(-ROOF_INSET_M) for b in city.buildings]
        return cls(city, [r for r in roofs if r.area > 5], xyz)


@dataclass(frozen=True)
class Patch:
    xyz_vehicle: np.ndarray
    centre_xy: np.ndarray  # the point on the roof, map frame
    drift: Drift
    prior_xy: np.ndarray

    def error(self, match) -> tuple[float, float]:
        """(position m at the patch's centre, heading deg) of a match against the truth."""
        est = match.to_map(self.drift.to_vehicle(np.array([[*self.centre_xy, 0.0]]))[:, :2])[0]
        return float(np.hypot(*(est - self.centre_xy))), float(
            abs(wrap_deg(match.yaw_deg - self.drift.yaw_deg))
        )


def draw_patch(scene: AirborneScene, rng: np.random.Generator) -> Patch:
    while True:
        roof = scene.roofs[rng.integers(len(scene.roofs))]
        x0, y0, x1, y1 = roof.bounds
        centre = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])
        if not roof.contains(shapely.Point(*centre)):
            continue
        xyz = scene.xyz_local
        pts = xyz[np.hypot(*(xyz[:, :2] - centre).T) < rng.uniform(*RADIUS_M)]
        if POINTS[0] <= len(pts) <= POINTS[1]:
            break
    drift = Drift(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(0, 360))
    prior = centre + rng.uniform(-1, 1, 2) * 10 / np.sqrt(2)
    return Patch(drift.to_vehicle(pts), centre, drift, prior)
