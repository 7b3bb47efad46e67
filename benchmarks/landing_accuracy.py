"""Landing-zone localization accuracy over seeded trials, fast matcher beside the thesis's.

Run: .venv/bin/python benchmarks/landing_accuracy.py [--trials 200] [--thesis-trials 20]

Trials: simulated scans (gcs.sim.lidar: tilting 2D LiDAR, clutter, range noise) of the
synthetic block and of the bundled Singapore CBD, and patches of the real Delft AHN3
LiDAR; heading uniform in 0-360 degrees, drift up to 50 m, prior error up to 10 m,
partial scans (a random sector removed in a third of the trials) and scale error up to
±10 % in a third. A success is an accepted match within 1 m and 2 degrees at the scan
centre; a false acceptance is an accepted match outside that. Goal: false acceptance 0,
success over 95 %, position p95 under 0.3 m and heading p95 under 1 degree (accepted).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.defaults import DEFAULT_MAP
from gcs.sim.lidar import Drift, simulate_scan
from perception.cloud import read_cloud
from perception.contour import rasterize_edges, roof_boundaries
from perception.filters import filter_roofs
from perception.matching import match_fast
from perception.matching_thesis import match_thesis
from perception.params import FilterParams
from planning.city import load_city
from planning.city.raster import map_contours
from planning.geo import ProjectedToLocal
from tests.perception.test_matching import CITY

DATA = Path(__file__).resolve().parents[1] / "data"


def trial_scan(kind, rng, singapore, delft):
    singapore, singapore_low = singapore
    drift = Drift(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(0, 360))
    if kind == "delft":
        city, xyz = delft
        lo, hi = xyz[:, :2].min(axis=0) + 25, xyz[:, :2].max(axis=0) - 25
        centre = rng.uniform(lo, hi)
        pts = xyz[np.hypot(*(xyz[:, :2] - centre).T) < 25]
        return city, drift.to_vehicle(pts), np.array([*centre, 30.0]), drift, None, (2.0, 20.0)
    city = CITY if kind == "synthetic" else singapore
    if kind == "synthetic":
        hover = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), 24.0])
        band = (5.0, 20.0)
    else:
        b = singapore.buildings[rng.choice(singapore_low)]
        p = b.footprint.representative_point()
        hover = np.array([p.x, p.y, b.top_m + 15.0])
        band = (3.0, b.top_m + 5.0)
    scan = simulate_scan(city, hover, drift, seed=int(rng.integers(1 << 30)))
    return city, scan.xyz_vehicle, hover, drift, drift.to_vehicle(hover[None])[0], band


def perturb(xyz, sensor, rng):
    notes = []
    if rng.random() < 1 / 3:  # partial: a 90-degree sector missing
        c = sensor[:2] if sensor is not None else xyz[:, :2].mean(axis=0)
        ang = np.arctan2(xyz[:, 1] - c[1], xyz[:, 0] - c[0])
        start = rng.uniform(-np.pi, np.pi)
        xyz = xyz[((ang - start) % (2 * np.pi)) > np.pi / 2]
        notes.append("partial")
    if rng.random() < 1 / 3:  # scale error about the scan centre
        s = rng.uniform(0.9, 1.1)
        c = xyz[:, :2].mean(axis=0)
        xyz = xyz.copy()
        xyz[:, :2] = c + (xyz[:, :2] - c) * s
        notes.append(f"scale {s:.2f}")
    return xyz, notes


def run_trial(kind, rng, singapore, delft, matchers):
    city, xyz, hover, drift, sensor, band = trial_scan(kind, rng, singapore, delft)
    xyz, _ = perturb(xyz, sensor, rng)
    f = filter_roofs(xyz, FilterParams(altitude_min_m=band[0], altitude_max_m=band[1]))
    edges = roof_boundaries(
        xyz[f.keep], f.cluster[f.keep], sensor_xyz=sensor, range_max_m=30.0 if sensor is not None else None
    )
    out = {}
    if len(edges) < 20:
        return {name: None for name in matchers}
    img, frame = rasterize_edges(edges, 0.1)
    prior = hover[:2] + rng.uniform(-1, 1, 2) * 10 / np.sqrt(2)
    r = 10 + 0.75 * max(img.shape) * 0.1
    map_img, map_frame = map_contours(city, (prior[0] - r, prior[1] - r, prior[0] + r, prior[1] + r), 0.1)
    hv = drift.to_vehicle(hover[None])[0]
    for name, fn in matchers.items():
        t = time.perf_counter()
        m = fn(img, frame, map_img, map_frame)
        dt = time.perf_counter() - t
        est = m.to_map(hv[:2])[0]
        out[name] = (
            m.accepted,
            float(np.hypot(*(est - hover[:2]))),
            float(abs((m.yaw_deg - drift.yaw_deg + 180) % 360 - 180)),
            dt,
        )
    return out


def summarize(name, rows):
    n = len(rows)
    acc = [r for r in rows if r is not None and r[0]]
    good = [r for r in acc if r[1] <= 1.0 and r[2] <= 2.0]
    false = len(acc) - len(good)
    pos = np.array([r[1] for r in good]) if good else np.array([np.nan])
    yaw = np.array([r[2] for r in good]) if good else np.array([np.nan])
    t = np.median([r[3] for r in rows if r is not None]) if any(r is not None for r in rows) else np.nan
    print(
        f"{name:<8} {n:6d} {len(good) / n:8.1%} {false / n:10.1%} {np.percentile(pos, 50):7.2f} "
        f"{np.percentile(pos, 95):7.2f} {np.percentile(yaw, 50):8.2f} {np.percentile(yaw, 95):8.2f} {t:8.3f}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--thesis-trials", type=int, default=20)
    args = ap.parse_args()
    singapore = load_city(DEFAULT_MAP)
    singapore_low = [
        i for i, b in enumerate(singapore.buildings) if 6 <= b.top_m <= 18 and b.footprint.area > 200
    ]
    dcity = load_city(DATA / "city3d" / "delft_bgt_buildings.geojson")
    cloud = read_cloud(DATA / "lidar" / "delft_ahn3_cropped_2.laz")
    delft = (dcity, ProjectedToLocal("EPSG:28992", frame=dcity.frame).to_local(*cloud.xyz.T))
    kinds = ["synthetic", "singapore", "delft"]
    rows = {"fast": [], "thesis": []}
    per_kind = {k: [] for k in kinds}
    for i in range(args.trials):
        rng = np.random.default_rng(i)
        kind = kinds[i % 3]
        matchers = {"fast": match_fast}
        if i < args.thesis_trials:
            matchers["thesis"] = match_thesis
        res = run_trial(kind, rng, (singapore, singapore_low), delft, matchers)
        for name, r in res.items():
            rows[name].append(r)
        per_kind[kind].append(res["fast"])
    print(
        f"{'matcher':<8} {'trials':>6} {'success':>8} {'false acc':>10} {'pos p50':>7} {'pos p95':>7} "
        f"{'yaw p50':>8} {'yaw p95':>8} {'match s':>8}"
    )
    for name, r in rows.items():
        if r:
            summarize(name, r)
    print("\nfast matcher by scene:")
    for kind, r in per_kind.items():
        summarize(kind[:8], r)


if __name__ == "__main__":
    main()
