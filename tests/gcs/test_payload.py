"""The payload's pieces without SITL: the drift between truth and belief, the drifting GPS
fix, where a track comes down through a roof's height."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from gcs.payload.drifted_gps import DriftedGps, GpsDrift
from gcs.payload.pose_watch import Pose, PoseWatch
from gcs.payload.rig import TruthSample, roof_crossing
from gcs.sim.estimate import Estimate
from gcs.sim.lidar import Drift
from planning.geo import LocalFrame

FRAME = LocalFrame(1.28836, 103.84955, 10.0)
HOME = np.array([-529.0, 206.0, 0.0])


def msg(kind: str, **fields):
    m = SimpleNamespace(**fields)
    m.get_type = lambda: kind
    m.get_srcSystem = lambda: 1
    m.get_srcComponent = lambda: 1
    return m


@pytest.mark.parametrize("truth_drift", [Drift(-525.0, 210.0, 5.2), Drift(-531.5, 201.0, -7.0)])
def test_the_drift_of_a_pose_is_the_one_that_made_it(truth_drift):
    belief = Estimate.observed(FRAME, HOME, truth_drift)
    true_map = np.array([-559.0, 236.0, 30.0])
    local = belief.local_from_map(true_map)
    pose = Pose(1000, tuple(true_map), 303.9, tuple(local), belief.local_heading_deg(303.9))
    got = pose.drift()
    assert got.x_m == pytest.approx(truth_drift.x_m, abs=1e-9)
    assert got.y_m == pytest.approx(truth_drift.y_m, abs=1e-9)
    assert got.yaw_deg == pytest.approx(truth_drift.yaw_deg, abs=1e-9)
    # the scan written through it lands where the autopilot believes it is
    assert np.allclose(Estimate.observed(FRAME, HOME, got).local_from_map(true_map), local)


class RecordingEncoder:
    def __init__(self) -> None:
        self.fixes: list[tuple] = []

    def gps_input_send(self, *fields) -> None:
        self.fixes.append(fields)


def feed(watch: PoseWatch, gps: DriftedGps, boot_ms: int, true_xy, yaw_deg, believed_yaw_deg, armed, up_m):
    lat, lon, _ = FRAME.to_geodetic(np.array([true_xy[0], true_xy[1], 0.0]))
    base = 128 if armed else 0
    watch.on_message(msg("HEARTBEAT", base_mode=base, custom_mode=4))
    watch.on_message(msg("ATTITUDE", time_boot_ms=boot_ms, yaw=math.radians(believed_yaw_deg)))
    watch.on_message(msg("LOCAL_POSITION_NED", x=0.0, y=0.0, z=-up_m))
    truth = msg("SIMSTATE", lat=round(lat * 1e7), lng=round(lon * 1e7), yaw=math.radians(yaw_deg))
    watch.on_message(truth)
    gps.on_truth()


def fix_xy(fields) -> np.ndarray:
    return FRAME.to_local(fields[6] / 1e7, fields[7] / 1e7, 0.0)[:2]


def test_the_fix_turns_about_home_by_the_compass_error_and_the_offset_ramps_in_after_take_off():
    watch = PoseWatch(FRAME, HOME)
    enc = RecordingEncoder()
    gps = DriftedGps(enc, watch, 10.0, GpsDrift((3.0, -4.0), ramp_s=10.0, start_above_m=3.0))
    # on the ground: the EKF's heading reads 5 degrees more than the truth
    feed(watch, gps, 1000, HOME[:2], 300.0, 305.0, armed=False, up_m=0.0)
    assert gps.rotation_deg == pytest.approx(-5.0, abs=1e-6)
    assert np.allclose(fix_xy(enc.fixes[-1]), HOME[:2], atol=0.02)
    # armed and climbing: the rotation is frozen; 20 m east of home reads turned clockwise
    east = HOME[:2] + np.array([20.0, 0.0])
    feed(watch, gps, 2000, east, 300.0, 309.0, armed=True, up_m=4.0)  # the ramp starts now
    assert gps.rotation_deg == pytest.approx(-5.0, abs=1e-6)
    turned = HOME[:2] + 20.0 * np.array([math.cos(math.radians(-5)), math.sin(math.radians(-5))])
    assert np.allclose(fix_xy(enc.fixes[-1]), turned, atol=0.02)
    feed(watch, gps, 7000, east, 300.0, 305.0, armed=True, up_m=10.0)  # half way
    assert np.allclose(fix_xy(enc.fixes[-1]), turned + np.array([1.5, -2.0]), atol=0.02)
    feed(watch, gps, 20000, east, 300.0, 305.0, armed=True, up_m=10.0)  # all of it
    assert np.allclose(fix_xy(enc.fixes[-1]), turned + np.array([3.0, -4.0]), atol=0.02)


def sample(ms: int, x: float, z: float) -> TruthSample:
    return TruthSample(ms, np.array([x, 0.0, z]), np.zeros(3), True, 9)


def test_the_roof_crossing_is_the_last_descent_through_the_roofs_height():
    track = [sample(0, 0.0, 0.0), sample(1, 1.0, 20.0), sample(2, 2.0, 16.0), sample(3, 3.0, 14.0)]
    track += [sample(4, 4.0, 0.0)]
    crossing = roof_crossing(track, 15.0)
    assert crossing is not None and crossing[0] == pytest.approx(2.5) and crossing[2] == pytest.approx(15.0)
    assert roof_crossing(track[:2], 15.0) is None  # it only climbed through it
