"""The fast matcher recovers a drifted scan's pose (heading uniform in 0-360 degrees, tens of
metres of drift, a prior 5 m off) in a distinctive synthetic city."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.sim.lidar import Drift, simulate_scan
from perception.contour import rasterize_edges, roof_boundaries
from perception.filters import filter_roofs
from perception.matching import match_fast
from perception.params import FilterParams
from planning.city.raster import map_contours
from tests.planning.synthetic import box_building, city_of

CITY = city_of(
    [
        box_building(0, 0, 0, 18, 11, 10.0, yaw_deg=12),
        box_building(1, 22, 6, 9, 20, 8.0, yaw_deg=-5),
        box_building(2, -6, 19, 14, 7, 12.0, yaw_deg=40),
        box_building(3, 9, -18, 7, 7, 9.0),
        box_building(4, -20, -8, 10, 16, 11.0, yaw_deg=70),
    ]
)


def _pose_error_at(hover, drift, m):
    hv = drift.to_vehicle(np.array([hover]))[0]
    est = m.to_map(hv[:2])[0]
    return float(np.hypot(*(est - np.asarray(hover[:2])))), abs((m.yaw_deg - drift.yaw_deg + 180) % 360 - 180)


@pytest.mark.parametrize("seed", range(4))
def test_recovers_the_drifted_pose(seed):
    rng = np.random.default_rng(seed)
    hover = (rng.uniform(-4, 4), rng.uniform(-4, 4), 24.0)
    drift = Drift(rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(0, 360))
    scan = simulate_scan(CITY, hover, drift, seed=seed)
    f = filter_roofs(scan.xyz_vehicle, FilterParams(altitude_min_m=5, altitude_max_m=20))
    edges = roof_boundaries(
        scan.xyz_vehicle[f.keep],
        f.cluster[f.keep],
        sensor_xyz=drift.to_vehicle(np.array([hover]))[0],
        range_max_m=30.0,
    )
    img, frame = rasterize_edges(edges, 0.1)
    prior = np.asarray(hover[:2]) + rng.uniform(-5, 5, 2)
    r = 10 + 0.75 * max(img.shape) * 0.1
    map_img, map_frame = map_contours(CITY, (prior[0] - r, prior[1] - r, prior[0] + r, prior[1] + r), 0.1)
    m = match_fast(img, frame, map_img, map_frame)
    err_m, err_deg = _pose_error_at(hover, drift, m)
    assert m.accepted, (
        f"rejected (r_pa {m.r_pa:.2f}, r_fspd {m.r_fspd:.2f}); error {err_m:.2f} m {err_deg:.2f} deg"
    )
    assert err_m < 0.5 and err_deg < 1.0, f"accepted a wrong pose: {err_m:.2f} m, {err_deg:.2f} deg"
