"""Landing-zone localization accuracy over seeded trials, fast matcher beside the thesis's.

Run: .venv/bin/python benchmarks/landing_accuracy.py [--trials 200] [--thesis-trials 20]
     [--spots corners|edges|vetted] [--delft-map lod1|bgt] [--first-seed N] [--no-second-look]

Trials cycle through five scenes: simulated scans (gcs.sim.lidar: the tilting 2D LiDAR
with clutter and range noise) of the synthetic block and of the three bundled OSM cities
(Singapore CBD, Moscow Danilovsky, Helsinki centre), and patches of the real Delft AHN3
LiDAR. The vehicle hovers 15 m above a perch spot, 2 m inside a corner of a roof (the
footprints that touch and share a height merged into one roof) whose top is in the
altitude band, as the perch-and-stare procedure puts it, with its altitude band (every
roof below the LiDAR); for Delft, a 25 m patch around such a spot, with the vehicle's own
position in its frame but no field of regard, and the map's footprints pushed out by the
eaves' overhang measured on the block. Each trial
draws a heading uniform in 0-360 degrees, a drift of up to 50 m, a prior error of up to
10 m, a partial scan (a 90-degree sector removed, a third of the trials; the scan's
geometry is not told) and a scale error up to ±10 % (a third). Each trial is judged on
the one scan and, unless --no-second-look, after the procedure's second look: a scan the
check refuses is followed by one from the same hover with the vehicle turned 90 degrees
(its own lost sector drawn anew, the frame's scale error the same), checked together with
the first (Delft's airborne patches have no sweep to turn: one look). A success is an
accepted match within 1 m and 2 degrees at the sensor; a false acceptance is an accepted
match outside that. Goal: false acceptance 0, success over 95 %, position p95 under 0.3 m and
heading p95 under 1 degree among accepted.

Reported apart (``--airborne-trials N`` each map, 0 to skip): the real AHN3 patches the way a
user has them. A patch of 25-30 m radius (20,000-35,000 points) around a random point
on a roof of the surveyed strip, turned and shifted by a drift as above, no sensor
position, the prior up to 10 m off, checked against the bare BGT footprints and against
the LoD1 model with the default parameters (``--airborne-overhang-m`` gives the eaves as
a prior). Judged at the patch's centre: accepted within 0.5 m and 2 degrees; wrong when
accepted over 1 m or 2 degrees off. Goal: at least 90 % within 0.5 m and 2 degrees, none
wrong, on each map.

Then the adversarial set (``--adversarial N`` draws, ``benchmarks/adversarial_scenes.py``):
scenes with no correct answer, or none the scan can tell. A mirrored map, a street of
identical houses and another city's map must never be accepted; a map without the
patch's own building must never give a landing there.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.airborne_patches import DELFT_MAPS, DELFT_OVERHANG_M, AirborneScene, draw_patch
from gcs.sim.lidar import Drift, simulate_scan
from missions.procedures.perch_and_stare import roof_band_m
from perception.localizability import predict_localization
from perception.params import BandReference, ContourParams, FilterParams
from perception.pipeline import LandingCheckParams, localize
from perception.scan_geometry import ScanGeometry
from planning.city import load_city
from planning.geo import wrap_deg
from tests.perception.test_matching import CITY

DATA = Path(__file__).resolve().parents[1] / "data"
OSM = {
    "singapore": DATA / "osm" / "singapore_cbd_buildings.geojson",
    "moscow": DATA / "osm" / "moscow_danilovsky.osm",
    "helsinki": DATA / "osm" / "helsinki_center.osm.pbf",
}
HOVER_ABOVE_ROOF_M = 15.0
PERCH_INSET_M = 2.0
DELFT_PATCH_M = 25.0  # patches of the airborne LiDAR as big as a 30 m scanner's scan
ROOF_JOIN_M = 0.5
VET_TRIES = 20  # footprints that touch and whose tops differ by less form one roof


def roof_outline(city, i, tolerance_m=ROOF_JOIN_M):
    """The roof building ``i`` is part of: its footprint merged with every footprint that
    touches it, directly or through others, with a top within ``tolerance_m`` (OSM maps
    often tile one roof with building parts, whose shared sides are not roof edges)."""
    top = city.top_m[i]
    members, todo = {i}, [i]
    while todo:
        b = city.buildings[todo.pop()]
        for j in city.tree.query(b.footprint.buffer(0.05), predicate="intersects"):
            if j not in members and abs(city.top_m[j] - top) <= tolerance_m:
                members.add(j)
                todo.append(j)
    roof = shapely.union_all([city.buildings[j].footprint.buffer(0.05) for j in members]).buffer(-0.05)
    if roof.geom_type != "Polygon":
        roof = next(g for g in roof.geoms if g.intersects(city.buildings[i].footprint.representative_point()))
    return roof


def perch_spot(city, candidates, rng, spots="corners"):
    """A point 2 m inside a random candidate roof's outline: at one of its corners (as the
    perch planner ranks spots, corners first), anywhere along it ("edges"), or at a corner
    whose scan the map predicts to localize ("vetted": where the procedure flies first,
    ``perception.localizability``; up to VET_TRIES corners are drawn)."""
    for _ in range(VET_TRIES if spots == "vetted" else 1):
        hover, band = _spot(city, candidates, rng, spots != "edges")
        if spots != "vetted" or predict_localization(city, hover, band).accepted:
            break
    return hover, band


def _spot(city, candidates, rng, at_corner):
    for _ in range(50):  # a roof with nothing over it (OSM parts can float above podiums)
        i = rng.choice(candidates)
        b = city.buildings[i]
        roof = roof_outline(city, i)
        over = city.tree.query(roof, predicate="intersects")
        if not any(city.top_m[j] > b.top_m and city.base_m[j] < b.top_m + HOVER_ABOVE_ROOF_M for j in over):
            break
    inner = roof.buffer(-PERCH_INSET_M, join_style="mitre")
    if inner.geom_type != "Polygon":
        inner = max(inner.geoms, key=lambda g: g.area)
    ring = np.asarray(inner.exterior.coords)[:-1, :2]
    if at_corner:
        d_in, d_out = ring - np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0) - ring
        cross = d_in[:, 0] * d_out[:, 1] - d_in[:, 1] * d_out[:, 0]
        turn = np.degrees(np.abs(np.arctan2(cross, np.einsum("ij,ij->i", d_in, d_out))))
        corners = np.flatnonzero(turn > 30)
        x, y = ring[rng.choice(corners)] if len(corners) else ring[rng.integers(len(ring))]
    else:
        p = inner.exterior.interpolate(rng.uniform(0, inner.exterior.length))
        x, y = p.x, p.y
    hover_z = b.top_m + HOVER_ABOVE_ROOF_M
    return np.array([x, y, hover_z]), roof_band_m(b.top_m, hover_z)


def trial_scan(kind, rng, scenes, spots="corners"):
    """(city, cloud, hover, drift, sensor, band, look_again): ``look_again`` takes a second
    scan from the same hover, the vehicle turned 90 degrees (None for Delft's airborne
    patches, which have no sweep to turn)."""
    drift = Drift(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(0, 360))
    if kind == "delft":
        city, candidates, xyz = scenes["delft"]
        centre, _ = perch_spot(city, candidates, rng, spots)
        pts = xyz[np.hypot(*(xyz[:, :2] - centre[:2]).T) < DELFT_PATCH_M]
        # the vehicle knows where it hovers in its own frame, not how the airborne survey
        # swept: a sensor position without a field of regard
        sensor = ScanGeometry(tuple(float(v) for v in drift.to_vehicle(centre[None])[0]))
        return city, drift.to_vehicle(pts), centre, drift, sensor, (2.0, 20.0), None
    if kind == "synthetic":
        city, band = CITY, (5.0, 20.0)
        hover = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), 24.0])
    else:
        city, candidates = scenes[kind]
        hover, band = perch_spot(city, candidates, rng, spots)
    scan = simulate_scan(city, hover, drift, seed=int(rng.integers(1 << 30)))
    # the sweep's compass heading (its along-track axis), from its yaw in the vehicle frame
    compass = (90.0 - scan.geometry.yaw_deg - drift.yaw_deg) % 360

    def look_again(seed: int):
        again = simulate_scan(city, hover, drift, seed=seed, heading_deg=(compass + 90.0) % 360)
        return again.xyz_vehicle, again.geometry

    return city, scan.xyz_vehicle, hover, drift, scan.geometry, band, look_again


def lose_sector(xyz, sensor, rng):
    """A third of the time, a 90-degree sector of the scan lost (the scan's geometry not told)."""
    if rng.random() >= 1 / 3:
        return xyz, False
    c = sensor.xy
    ang = np.arctan2(xyz[:, 1] - c[1], xyz[:, 0] - c[0])
    start = rng.uniform(-np.pi, np.pi)
    return xyz[((ang - start) % (2 * np.pi)) > np.pi / 2], True


def scaled(xyz, sensor, s, centre):
    """The vehicle frame's scale error: plan positions scaled by ``s`` about ``centre``."""
    xyz = xyz.copy()
    xyz[:, :2] = centre + (xyz[:, :2] - centre) * s
    x, y = centre + (sensor.xy - centre) * s
    return xyz, replace(sensor, sensor_xyz=(x, y, sensor.sensor_xyz[2]))


def perturb(xyz, sensor, rng):
    """A partial scan and, a third of the time, a scale error up to 10 % (about the scan's
    centre, the sensor with it); the scale and its centre are returned for a second scan
    in the same frame."""
    notes, frame_scale = [], None
    xyz, lost = lose_sector(xyz, sensor, rng)
    if lost:
        notes.append("partial")
    if rng.random() < 1 / 3:
        frame_scale = (rng.uniform(0.9, 1.1), xyz[:, :2].mean(axis=0))
        xyz, sensor = scaled(xyz, sensor, *frame_scale)
        notes.append(f"scale {frame_scale[0]:.2f}")
    return xyz, sensor, notes, frame_scale


def _judge(loc, probe, hover, drift, dt, notes):
    """(accepted, position error m, heading error deg, seconds, reason, notes) of a localization."""
    m = loc.match
    if m is None:
        return (False, np.inf, np.inf, dt, loc.reason, notes)
    est = m.to_map(probe[:2])[0]
    return (
        m.accepted,
        float(np.hypot(*(est - hover[:2]))),
        float(abs(wrap_deg(m.yaw_deg - drift.yaw_deg))),
        dt,
        m.reason,
        notes,
    )


def run_trial(kind, rng, scenes, matchers, spots="corners", second_look=False, seed=0):
    """Each matcher's verdict on one scan; with ``second_look``, also the fast matcher's
    after the procedure's second look: a scan it refuses is followed by one turned 90
    degrees (its own lost sector drawn anew, the frame's scale error the same), and the
    two are checked as one."""
    city, xyz, hover, drift, sensor, band, look_again = trial_scan(kind, rng, scenes, spots)
    xyz, sensor, notes, frame_scale = perturb(xyz, sensor, rng)
    probe = sensor.xy  # where the truth is read: the sensor (scaled with the frame)
    prior = hover[:2] + rng.uniform(-1, 1, 2) * 10 / np.sqrt(2)
    out = {}
    for name in matchers:
        params = LandingCheckParams(
            # the procedure's band, from the map's roof in the vehicle's frame
            filters=FilterParams(
                altitude_min_m=band[0], altitude_max_m=band[1], altitude_reference=BandReference.FRAME
            ),
            contour=ContourParams(map_overhang_m=DELFT_OVERHANG_M if kind == "delft" else 0.0),
            matcher=name,
        )
        t = time.perf_counter()
        loc = localize(xyz, city, prior, sensor, params)
        out[name] = _judge(loc, probe, hover, drift, time.perf_counter() - t, notes)
        if name != "fast" or not second_look:
            continue
        out[LOOKED] = out["fast"]
        if out["fast"][0] or look_again is None:
            continue
        rng2 = np.random.default_rng((seed, 2))  # the first look's draws stay as they were
        xyz2, sensor2 = look_again(int(rng2.integers(1 << 30)))
        xyz2, _ = lose_sector(xyz2, sensor2, rng2)
        if frame_scale is not None:
            xyz2, sensor2 = scaled(xyz2, sensor2, *frame_scale)
        both = ScanGeometry.merged([sensor, sensor2])
        t = time.perf_counter()
        loc = localize(np.vstack([xyz, xyz2]), city, prior, both, params)
        out[LOOKED] = _judge(loc, both.xy, hover, drift, time.perf_counter() - t, [*notes, "2nd look"])
    return out


def summarize(name, rows):
    n = len(rows)
    acc = [r for r in rows if r[0]]
    good = [r for r in acc if r[1] <= 1.0 and r[2] <= 2.0]
    false = len(acc) - len(good)
    pos = np.array([r[1] for r in good]) if good else np.array([np.nan])
    yaw = np.array([r[2] for r in good]) if good else np.array([np.nan])
    t = np.median([r[3] for r in rows])
    print(
        f"{name:<15} {n:6d} {len(good) / n:8.1%} {false:6d} {np.percentile(pos, 50):7.2f} "
        f"{np.percentile(pos, 95):7.2f} {np.percentile(yaw, 50):8.2f} {np.percentile(yaw, 95):8.2f} {t:8.3f}"
    )


LOOKED = "fast, 2nd look"  # the fast matcher after the procedure's second look
HEADER = (
    f"{'':<15} {'trials':>6} {'success':>8} {'false':>6} {'pos p50':>7} {'pos p95':>7} "
    f"{'yaw p50':>8} {'yaw p95':>8} {'s/trial':>8}"
)


def load_scenes(delft_map: str = "lod1") -> dict:
    """The three OSM cities' maps and candidate roofs; Delft's map, candidate roofs and
    airborne points (in the map's local frame)."""
    scenes = {}
    for kind, path in OSM.items():
        city = load_city(path)
        tops = city.top_m
        candidates = [
            i
            for i, b in enumerate(city.buildings)
            if 6 <= tops[i] <= 40 and b.footprint.buffer(-3).area > 100
        ]
        scenes[kind] = (city, candidates)
    delft = AirborneScene.load(delft_map)  # the map and the strip in its local frame
    dcity, xyz = delft.city, delft.xyz_local
    lo, hi = xyz[:, :2].min(axis=0) + DELFT_PATCH_M, xyz[:, :2].max(axis=0) - DELFT_PATCH_M
    inside = [
        i
        for i, b in enumerate(dcity.buildings)
        if (lo <= b.footprint.centroid.coords[0]).all()
        and (b.footprint.centroid.coords[0] <= hi).all()
        and b.footprint.buffer(-3).area > 20
    ]
    scenes["delft"] = (dcity, inside, xyz)
    return scenes


def airborne_trial(scene, rng, params):
    """(accepted, position error m, heading error deg, seconds, points) of one user's patch."""
    patch = draw_patch(scene, rng)
    t = time.perf_counter()
    m = localize(patch.xyz_vehicle, scene.city, patch.prior_xy, None, params).match
    dt = time.perf_counter() - t
    if m is None:
        return False, np.inf, np.inf, dt, len(patch.xyz_vehicle)
    err_m, err_deg = patch.error(m)
    return m.accepted, err_m, err_deg, dt, len(patch.xyz_vehicle)


def airborne(trials: int, first_seed: int, overhang_m: float | None = None) -> None:
    """The default parameters, as a user has them (``overhang_m``: the eaves given as a prior)."""
    params = LandingCheckParams()
    if overhang_m is not None:
        params = LandingCheckParams(contour=ContourParams(map_overhang_m=overhang_m))
    told = "the defaults" if overhang_m is None else f"[contour] map_overhang_m {overhang_m:g}"
    print(
        f"\nreal airborne patches (AHN3 Delft, no sensor position), "
        f"seeds {first_seed}-{first_seed + trials - 1}, {told}:"
    )
    print(
        f"{'map':<15} {'trials':>6} {'accepted':>8} {'<=0.5m,2deg':>11} {'wrong':>6} {'pos p50':>7} "
        f"{'pos p95':>7} {'yaw p95':>8} {'points':>7} {'s/trial':>8}"
    )
    for name in ("bgt", "lod1"):
        scene = AirborneScene.load(name)
        rows = [
            airborne_trial(scene, np.random.default_rng((first_seed + i, 7)), params) for i in range(trials)
        ]
        acc = [r for r in rows if r[0]]
        good = [r for r in acc if r[1] <= 0.5 and r[2] <= 2.0]
        wrong = [r for r in acc if r[1] > 1.0 or r[2] > 2.0]
        pos = np.array([r[1] for r in acc]) if acc else np.array([np.nan])
        yaw = np.array([r[2] for r in acc]) if acc else np.array([np.nan])
        print(
            f"{name:<15} {trials:6d} {len(acc) / trials:8.1%} {len(good) / trials:11.1%} {len(wrong):6d} "
            f"{np.percentile(pos, 50):7.2f} {np.percentile(pos, 95):7.2f} {np.percentile(yaw, 95):8.2f} "
            f"{np.median([r[4] for r in rows]):7.0f} {np.median([r[3] for r in rows]):8.3f}"
        )


def adversarial(trials: int, first_seed: int) -> None:
    from benchmarks.adversarial_scenes import run

    rows = run(trials, first_seed)
    print(f"\nadversarial set, seeds {first_seed}-{first_seed + trials - 1}, the default parameters:")
    print(f"{'case':<26} {'draws':>5} {'match accepted':>14} {'> 1 m off':>9} {'land':>4}")
    for case in dict.fromkeys(r.case for r in rows):
        picked = [r for r in rows if r.case == case]
        accepted = [r for r in picked if r.accepted]
        off = sum(1 for r in accepted if not r.error_m <= 1.0)  # nan (no truth) counts as off
        print(f"{case:<26} {len(picked):5d} {len(accepted):14d} {off:9d} {sum(r.land for r in picked):4d}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--thesis-trials", type=int, default=20)
    ap.add_argument("--verbose", action="store_true", help="print every failed trial")
    ap.add_argument(
        "--first-seed",
        type=int,
        default=0,
        help="trials use seeds from here (the defaults were tuned on 0-199)",
    )
    ap.add_argument(
        "--spots",
        choices=["corners", "edges", "vetted"],
        default="corners",
        help="hover over roof corners (as the perch planner ranks them), anywhere along roof edges, "
        "or over corners the map predicts to localize (as the procedure flies first)",
    )
    ap.add_argument(
        "--delft-map",
        choices=sorted(DELFT_MAPS),
        default="lod1",
        help="Delft's map: the LoD1 3D model (footprints with roof heights) or the bare BGT footprints",
    )
    ap.add_argument(
        "--no-second-look",
        action="store_true",
        help="only the one scan (by default a refused scan is followed by the procedure's second look)",
    )
    ap.add_argument(
        "--airborne-trials",
        type=int,
        default=50,
        help="real airborne patches per Delft map (bare footprints, LoD1), reported apart; 0 to skip",
    )
    ap.add_argument(
        "--airborne-overhang-m",
        type=float,
        default=None,
        help=f"the eaves the airborne patches' maps are pushed out by, as a prior (default: none; "
        f"the Delft strip's measured median is {DELFT_OVERHANG_M} m)",
    )
    ap.add_argument(
        "--adversarial",
        type=int,
        default=20,
        help="draws of the adversarial set (benchmarks/adversarial_scenes.py); 0 to skip",
    )
    args = ap.parse_args()
    if args.adversarial:
        adversarial(args.adversarial, args.first_seed)
    if args.airborne_trials:
        airborne(args.airborne_trials, args.first_seed, args.airborne_overhang_m)
    if not args.trials:
        return
    scenes = load_scenes(args.delft_map)
    kinds = ["synthetic", "singapore", "moscow", "helsinki", "delft"]
    looks = ["fast"] + ([] if args.no_second_look else [LOOKED])
    rows = {name: [] for name in [*looks, "thesis"]}
    per_kind = {look: {k: [] for k in kinds} for look in looks}
    for i in range(args.trials):
        seed = args.first_seed + i
        rng = np.random.default_rng(seed)
        kind = kinds[i % len(kinds)]
        matchers = ["fast"] + (["thesis"] if i < args.thesis_trials else [])
        res = run_trial(kind, rng, scenes, matchers, args.spots, not args.no_second_look, seed)
        for name, r in res.items():
            rows[name].append(r)
            if args.verbose and not (r[0] and r[1] <= 1 and r[2] <= 2):
                verdict = "FALSE ACCEPT" if r[0] else "rejected"
                print(f"  trial {i} {kind} {name}: {verdict} {r[1]:.2f} m {r[2]:.2f} deg {r[5]} - {r[4]}")
        for look in looks:
            per_kind[look][kind].append(res[look])
    last = args.first_seed + args.trials - 1
    print(f"hover spots: {args.spots}; Delft map: {args.delft_map}; seeds {args.first_seed}-{last}")
    print(HEADER)
    for name, r in rows.items():
        if r:
            summarize(name, r)
    for look in looks:
        print(f"\n{look}, by scene:")
        for kind, r in per_kind[look].items():
            summarize(kind, r)
        print(f"\n{look}, by perturbation (partial: a 90-degree sector lost, the scan's geometry not told):")
        for cond in ("clean", "partial", "scale", "partial+scale"):
            picked = [r for r in rows[look] if _condition(r[5]) == cond]
            if picked:
                summarize(cond, picked)


def _condition(notes) -> str:
    partial, scaled = "partial" in notes, any(n.startswith("scale") for n in notes)
    return "partial+scale" if partial and scaled else "partial" if partial else "scale" if scaled else "clean"


if __name__ == "__main__":
    main()
