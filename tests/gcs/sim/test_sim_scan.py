"""A GPS-denied copter hovers over a roof, takes a LiDAR scan on IMAGE_START_CAPTURE,
announces it with CAMERA_IMAGE_CAPTURED, and the GCS downloads it over MAVLink FTP
through a lossy link and reads it back as a cloud in the vehicle's drifted frame."""

from __future__ import annotations

import math
import time

import numpy as np
import shapely

from gcs.mock_links import FaultModel
from gcs.sim.config import SimConfig
from gcs.sim.estimate import DriftParams
from gcs.sim.in_process import start_simulated
from perception.cloud import read_cloud
from planning.geo import wrap_deg
from tests.gcs.sim.conftest import wait_until


def test_gps_denied_scan_announced_downloaded_and_in_the_drifted_frame(singapore, tmp_path):
    cfg = SimConfig(speedup=20, gps_denied=True, drift=DriftParams(6.0, 8.0, seed=4))
    with start_simulated(singapore, cfg, FaultModel(drop=0.05, seed=8)) as s:
        v, sim = s.vehicle, s.sim
        wait_until(lambda: all(math.isfinite(c) for c in v.state.local_ned_m), 5, "a local position")
        assert math.isnan(v.state.lat_deg)  # GPS-denied, no origin yet: no global position
        # the nearest building to home with a roof of some size
        home = sim.estimate.home_m
        near = singapore.tree.query(shapely.Point(*home[:2]).buffer(80), predicate="intersects")
        near = [i for i in near if singapore.footprints[i].area > 300]
        target = min(near, key=lambda i: singapore.footprints[i].distance(shapely.Point(*home[:2])))
        roof = singapore.footprints[target]
        top = float(singapore.top_m[target])
        centre_map = np.array([roof.centroid.x, roof.centroid.y, top + 20.0])
        # the GCS aims in the vehicle's own frame; with the true drift (known only to the
        # test) the aim lands over the roof
        aim = sim.estimate.local_from_map(centre_map)
        v.set_mode("GUIDED")
        v.arm()
        v.takeoff(float(top + 20.0 - home[2]))
        wait_until(lambda: -v.state.local_ned_m[2] > top + 19.0 - home[2], 30, "the climb")

        # a guided target has no answer and the link drops 5 %: sent again every second
        # until it shows, as the procedures do (a test that sent it once failed in CI)
        def resending(yaw_deg, arrived):
            last = [-math.inf]

            def check() -> bool:
                if time.monotonic() - last[0] >= 1.0:
                    v.goto_local(aim[1], aim[0], -aim[2], yaw_deg=yaw_deg)
                    last[0] = time.monotonic()
                return arrived()

            return check

        over_roof = resending(
            None,
            lambda: np.linalg.norm(sim.true_position_m - centre_map) < 0.5 and sim.kin.ground_speed_m_s < 0.2,
        )
        wait_until(over_roof, 40, "the hover over the roof")
        scan = v.capture_scan(tmp_path, timeout_s=30)
        cloud = read_cloud(scan.cloud)
        assert 5_000 < len(cloud) < 200_000
        assert scan.meta["points"] == len(cloud)
        assert scan.url.startswith("mftp://") and scan.index == 0
        # the sidecar's sensor position is what LOCAL_POSITION_NED says, in ENU
        n, e, d = v.state.local_ned_m
        assert np.allclose(scan.meta["sensor_local_m"], [e, n, -d], atol=0.3)
        # in the vehicle's frame the roof is not where the map has it; with the true drift it is
        on_map = sim.estimate.map_from_local(cloud.xyz)
        inside = shapely.contains_xy(roof, on_map[:, 0], on_map[:, 1])
        on_roof = inside & (np.abs(on_map[:, 2] - top) < 0.3)
        assert on_roof.mean() > 0.15
        as_if_map = cloud.xyz + home
        inside_naive = shapely.contains_xy(roof, as_if_map[:, 0], as_if_map[:, 1])
        assert (inside_naive & (np.abs(as_if_map[:, 2] - top) < 0.3)).sum() < on_roof.sum()
        # a target with a yaw turns the hovering vehicle, and the scanner's sweep with it
        turned = (v.state.yaw_deg + 90.0) % 360
        wait_until(resending(turned, lambda: abs(wrap_deg(v.state.yaw_deg - turned)) < 1.0), 10, "the turn")
        again = v.capture_scan(tmp_path / "second", timeout_s=30)
        sweep = (again.meta["scanner_yaw_deg"] - scan.meta["scanner_yaw_deg"]) % 360
        assert abs(sweep - 270.0) < 2.0  # compass clockwise +90 is counter-clockwise -90
        assert np.allclose(again.meta["sensor_local_m"], scan.meta["sensor_local_m"], atol=0.5)
        # once the GCS sets the origin a global position appears, carrying the drift
        lat0, lon0, alt0 = singapore.frame.to_geodetic(home)

        # SET_GPS_GLOBAL_ORIGIN has no answer and the link drops 5 %: sent until it shows
        def origin_known() -> bool:
            v.set_origin(float(lat0), float(lon0), float(alt0))
            return math.isfinite(v.state.lat_deg)

        wait_until(origin_known, 5, "a global position")
        st = v.state
        believed = singapore.frame.to_local(st.lat_deg, st.lon_deg)
        error = np.hypot(*(believed[:2] - sim.true_position_m[:2]))
        assert error > 2.0  # the estimate is not the truth
        assert sim.kin.crashed is None


def test_a_lost_announcement_is_asked_for_again(singapore, tmp_path):
    """The first CAMERA_IMAGE_CAPTURED never arrives; the GCS asks for it by its index."""
    with start_simulated(singapore, SimConfig(speedup=20)) as s:
        v, sim = s.vehicle, s.sim
        wait_until(lambda: all(math.isfinite(c) for c in v.state.local_ned_m), 5, "a local position")
        streams = sim.streams
        real_send, dropped = streams.send, []

        def lossy_send(msg, component=1):
            if msg.get_type() == "CAMERA_IMAGE_CAPTURED" and not dropped:
                dropped.append(msg)  # kept for a re-request, never sent
                return
            real_send(msg, component)

        streams.send = lossy_send  # what the streams put on the link
        v.set_mode("GUIDED")
        v.arm()
        v.takeoff(25)
        wait_until(lambda: -v.state.local_ned_m[2] > 24, 30, "the climb")
        scan = v.capture_scan(tmp_path, timeout_s=20, rerequest_s=1.0)
        assert dropped and scan.index == 0 and scan.cloud.exists()
        assert streams.captures[101].again(0) is dropped[0]  # the re-sent one is the first
