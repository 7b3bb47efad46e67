"""Landing-check parameters; defaults are the thesis's chapter 4 values."""

from __future__ import annotations

import enum
from dataclasses import dataclass

from planning.errors import InputError
from planning.param_bounds import Bounded, within


class BandReference(enum.StrEnum):
    """What the altitude band is measured from."""

    # the ground the scan's own lowest returns show (perception.scan_ground): for a cloud
    # whose heights are in a datum the check does not know (NAP, ellipsoidal, a frame whose
    # zero is the take-off point). The map's roofs are taken in the same band above its ground
    SCAN_GROUND = "scan_ground"
    # the cloud's own z, as given: for a caller that knows where the roofs are in it (the
    # procedure sets the band from the map's roof height in the vehicle's frame)
    FRAME = "frame"


@dataclass(frozen=True)
class FilterParams(Bounded):
    """Sec. 4.3: an altitude band, 16-neighbour PCA normals, clusters >= 80 points.

    Three defaults depart from the thesis. The band is 2-20 m above the ground the scan
    shows, not 5-20 m in the cloud's frame: a cloud's heights may be in any datum, and the
    row houses, annexes and sheds of an old town have roofs from 2 m up (on the Delft
    strip's airborne patches, 30 draws: 5-20 m in the frame accepted 25, 3 of them off by
    over 2 degrees; 2-20 m accepted 28, none wrong). The slope limit is 70 degrees, not 45.
    Walls (90 degrees) still go; the steep pitched roofs of real cities stay whole, so
    their outline is the footprint's and not a ragged remainder (Delft patches localized
    6/20 at 45 degrees and 9/20 at 70, the other scenes unchanged).
    ``FilterParams.thesis()`` gives the thesis's values exactly.
    """

    altitude_min_m: float = within(2.0, -500, 9000)
    altitude_max_m: float = within(20.0, -500, 9000)
    altitude_reference: BandReference = BandReference.SCAN_GROUND
    normal_neighbours: int = within(16, 3, 500)
    # a tilting line scanner samples densely along lines and sparsely across them; the
    # neighbourhood is bounded by a radius as in the thesis, so it spans several lines
    normal_radius_m: float = within(1.5, 0.05, 20)
    slope_max_deg: float = within(70.0, 0, 90)
    # surface variation (smallest PCA eigenvalue over their sum) above which it is foliage
    planarity_max: float = within(0.06, 0, 1)
    cluster_distance_m: float = within(0.5, 0.05, 10)
    cluster_min_points: int = within(80, 1, 1000000)
    # normals and clusters are computed per voxel of this size (their centroid), then
    # handed back to the points in it
    voxel_m: float = within(0.15, 0.001, 2)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.altitude_min_m < self.altitude_max_m:
            raise InputError(
                f"altitude_min_m {self.altitude_min_m} must be below altitude_max_m {self.altitude_max_m}"
            )

    @classmethod
    def thesis(cls) -> FilterParams:
        """The thesis's filter: 5-20 m in the cloud's frame, a 45 degree slope limit, no
        foliage test, no thinning."""
        return cls(
            altitude_min_m=5.0,
            altitude_reference=BandReference.FRAME,
            slope_max_deg=45.0,
            planarity_max=1.0,
            voxel_m=1e-3,
        )


@dataclass(frozen=True)
class ContourParams(Bounded):
    """Sec. 4.4: alpha-hull radius alpha_h = 2 m, raster resolution r_es = 0.1 m/pixel."""

    alpha_m: float = within(2.0, 0.1, 50)
    resolution_m: float = within(0.1, 0.01, 2)
    # boundary edges near the LiDAR's maximum range are where its coverage ends, not roof
    # outlines (the vehicle knows where it scanned from, in its own frame)
    coverage_margin_m: float = within(1.5, 0, 100)
    # roof points are thinned to one per square of this side before triangulation
    thin_cell_m: float = within(0.25, 0.01, 5)
    # the outward-drop test: beyond a real roof edge the LiDAR saw the surface step by
    # edge_step_m within probe_m (plus the roof's shadow, up to shadow_max_m)
    edge_step_m: float = within(1.0, 0, 50)
    probe_m: float = within(2.0, 0.1, 50)
    probe_step_m: float = within(0.4, 0.01, 10)
    probe_cell_m: float = within(0.5, 0.05, 10)
    shadow_max_m: float = within(8.0, 0, 200)
    # beyond a roof edge, a taller surface first seen past this unseen gap casts the
    # shadow the edge bounds: a taller neighbour's wall that faces the sensor is seen at
    # its foot, within a probe step or two
    shadow_gap_m: float = within(1.0, 0, 50)
    # an edge with nothing beyond it that lies on a straight run along a ray from the
    # sensor bounds a region the scan lost (a shadow, a sector not swept), not a roof
    drop_shadow_rays: bool = True
    # the outline runs through the outermost (thinned) roof points, which lie inside the
    # true edge; it is pushed out by this fraction of their spacing, the larger of
    # thin_cell_m and the measured point spacing, before matching (0: as extracted). In
    # simulated scans of the four synthetic and OSM scenes the raw outline lay 0.048-0.061 m
    # inside the roof edge (median over 24 scans each), 0.22 of the 0.25 m thinning cell
    edge_offset_spacing_fraction: float = within(0.22, 0, 1)
    # where the map's outline lies inside the roof edge a LiDAR sees: 0 for outlines traced
    # from aerial imagery (OSM), about 0.27 m for cadastral wall lines under eaves (the
    # Dutch BGT/BAG: the median on the Delft block's own LiDAR, measured by
    # scripts/measure_overhang.py); the map's outline is pushed out by it before matching
    # (the fast matcher)
    map_overhang_m: float = within(0.0, 0, 5)
