import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from pyproj import Geod

from planning.errors import InputError
from planning.geo import LocalFrame, ProjectedToLocal, wrap_deg


@given(st.floats(-70, 70), st.floats(-179, 179), st.floats(-3000, 3000), st.floats(-3000, 3000))
def test_local_geodetic_round_trip(lat0, lon0, x, y):
    frame = LocalFrame(lat0, lon0)
    geo = frame.to_geodetic(np.array([x, y, 12.5]))
    back = frame.to_local(geo[0], geo[1], geo[2])
    # PROJ's aeqd inverse snaps points within ~0.6 mm of the origin onto it (EPS10 rad)
    assert np.allclose(back, [x, y, 12.5], atol=1e-3)


@given(st.floats(-70, 70), st.floats(-179, 179), st.floats(0, 360), st.floats(1, 3000))
def test_distance_and_bearing_from_origin_are_geodesic(lat0, lon0, az_deg, dist_m):
    lon, lat, _ = Geod(ellps="WGS84").fwd(lon0, lat0, az_deg, dist_m)
    x, y, _ = LocalFrame(lat0, lon0).to_local(lat, lon)
    # PROJ's aeqd is exact to well under a millimetre; near the origin that floor (its
    # EPS10 snapping, ~0.6 mm) is what limits distance and bearing, not the projection
    assert np.hypot(x, y) == pytest.approx(dist_m, rel=1e-7, abs=1e-3)
    bearing_error = wrap_deg(np.degrees(np.arctan2(x, y)) - az_deg)
    assert abs(bearing_error) < max(1e-5, np.degrees(1e-3 / dist_m))


def test_projected_crs_maps_rd_new_into_true_north_frame():
    to_local = ProjectedToLocal("EPSG:28992", centre_xy=(85000.0, 447000.0))
    a = to_local.to_local(85000.0, 447000.0)
    b = to_local.to_local(85000.0, 447100.0)  # 100 m grid north
    assert np.allclose(a[:2], 0, atol=1e-6)
    assert np.linalg.norm(b - a) == pytest.approx(100.0, rel=2e-4)  # RD scale factor ~0.9999
    # RD grid north differs from true north by the meridian convergence near Delft
    convergence = np.degrees(np.arctan2(b[0] - a[0], b[1] - a[1]))
    assert 0.05 < abs(convergence) < 1.0
    assert np.allclose(to_local.from_local(b)[:2], [85000.0, 447100.0], atol=1e-4)


def test_bad_frames_are_clear_errors():
    with pytest.raises(InputError, match="latitude"):
        LocalFrame(95.0, 0.0)
    with pytest.raises(InputError, match="unknown coordinate reference system"):
        ProjectedToLocal("EPSG:999999", centre_xy=(0, 0))
    with pytest.raises(InputError, match="geographic"):
        ProjectedToLocal("EPSG:4326", centre_xy=(0, 0))


def test_rotate_deg_turns_east_towards_north():
    from planning.geo import rotate_deg

    assert np.allclose(rotate_deg([[1.0, 0.0]], 90.0), [[0.0, 1.0]])
    pts = np.random.default_rng(0).normal(size=(50, 2))
    assert np.allclose(rotate_deg(rotate_deg(pts, 37.0), -37.0), pts)
