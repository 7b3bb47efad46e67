"""Scenes built so that no correct answer exists, or none the scan can tell: the landing
check must refuse every one (issue 36's "never wrong", proved on purpose).

- ``own_building_removed``: a real Delft airborne patch, the building under its centre
  taken out of the map;
- ``map_mirrored``: the same patches against the map mirrored about the patch's centre;
- ``map_shifted_a_pitch``: the map shifted by the step from the patch's building to its
  nearest neighbour's, so the prior points at the neighbour (a row house's twin);
- ``identical_street``: a simulated scan over the middle of a street of 24 identical
  houses, longer than the scan, with the prior a house or two off;
- ``other_city``: a Delft patch matched to Moscow's and to Singapore's map.

Each case counts its acceptances; for the first three it also says how far from the
truth an accepted pose was. Shared by ``landing_accuracy.py`` (``--adversarial N``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import shapely
import shapely.affinity

from benchmarks.airborne_patches import AirborneScene, Patch, draw_patch
from gcs.sim.lidar import Drift, simulate_scan
from perception.params import BandReference, FilterParams
from perception.pipeline import LandingCheckParams, check_landing, localize
from planning.city import load_city
from planning.city.model import Building, City
from planning.geo import LocalFrame

HOUSE_M = (8.0, 10.0)  # a terraced house's width along the street, and depth
GAP_M = 3.0
HOUSES = 24
HOUSE_TOP_M = 9.0


@dataclass(frozen=True)
class Outcome:
    case: str
    accepted: bool  # the match
    error_m: float  # of an accepted pose against the truth where one exists (nan: none)
    reason: str
    land: bool = False  # the verdict on a 3 m zone at the patch's centre, where there is one


def _with_buildings(city: City, buildings) -> City:
    return City(tuple(buildings), city.frame, name=city.name)


def _building_under(city: City, xy) -> int | None:
    hits = city.tree.query(shapely.Point(*xy), predicate="intersects")
    return int(hits[0]) if len(hits) else None


def _moved(city: City, how) -> City:
    return _with_buildings(city, [replace(b, footprint=how(b.footprint)) for b in city.buildings])


def _judge(case: str, patch: Patch, city: City, params: LandingCheckParams) -> Outcome:
    zone = patch.centre_xy + 1.5 * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])
    report = check_landing(patch.xyz_vehicle, city, [zone], patch.prior_xy, None, params)
    m = report.match
    if m is None or not m.accepted:
        return Outcome(case, False, float("nan"), m.reason if m else "no outline")
    return Outcome(case, True, patch.error(m)[0], report.reason, report.land)


def delft_cases(scene: AirborneScene, rng: np.random.Generator, params: LandingCheckParams) -> list[Outcome]:
    """The three altered-map cases on one real patch."""
    patch = draw_patch(scene, rng)
    city, out = scene.city, []
    own = _building_under(city, patch.centre_xy)
    if own is not None:
        rest = [b for i, b in enumerate(city.buildings) if i != own]
        out.append(_judge("own_building_removed", patch, _with_buildings(city, rest), params))
        centroids = np.array([[b.footprint.centroid.x, b.footprint.centroid.y] for b in city.buildings])
        mine = centroids[own]
        d = np.hypot(*(centroids - mine).T)
        d[own] = np.inf
        step = mine - centroids[int(np.argmin(d))]  # the neighbour moved onto the patch's building
        shifted = _moved(city, lambda fp: shapely.affinity.translate(fp, *step))
        out.append(_judge("map_shifted_a_pitch", patch, shifted, params))
    cx, cy = patch.centre_xy
    mirrored = _moved(city, lambda fp: shapely.affinity.scale(fp, -1.0, 1.0, origin=(cx, cy)))
    out.append(_judge("map_mirrored", patch, mirrored, params))
    return out


def identical_street() -> City:
    """A row of identical flat-roofed houses along x, longer than any scan."""
    w, depth = HOUSE_M
    houses = [
        Building(f"house{i}", shapely.box(i * (w + GAP_M), 0.0, i * (w + GAP_M) + w, depth), 0.0, HOUSE_TOP_M)
        for i in range(HOUSES)
    ]
    return City(tuple(houses), LocalFrame(52.0, 4.36, 0.0), name="identical street")


def street_case(city: City, rng: np.random.Generator, params: LandingCheckParams) -> Outcome:
    w, depth = HOUSE_M
    house = HOUSES // 2 + int(rng.integers(-2, 3))
    x = house * (w + GAP_M) + rng.uniform(1, w - 1)
    hover = np.array([x, rng.uniform(2, depth - 2), HOUSE_TOP_M + 15])
    drift = Drift(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(0, 360))
    scan = simulate_scan(city, hover, drift, seed=int(rng.integers(1 << 30)))
    prior = hover[:2] + np.array([rng.choice([-1, 1]) * rng.integers(1, 3) * (w + GAP_M), 0.0])
    framed = replace(
        params,
        filters=replace(params.filters, altitude_min_m=5.0, altitude_reference=BandReference.FRAME),
    )
    m = localize(scan.xyz_vehicle, city, prior, scan.geometry, framed).match
    if m is None or not m.accepted:
        return Outcome("identical_street", False, float("nan"), m.reason if m else "no outline")
    est = m.to_map(drift.to_vehicle(hover[None])[:, :2])[0]
    return Outcome("identical_street", True, float(np.hypot(*(est - hover[:2]))), m.reason)


def other_city_case(patch: Patch, name: str, city: City, rng: np.random.Generator, params) -> Outcome:
    """A Delft patch against another city's map, the prior on one of its roofs."""
    b = city.buildings[int(rng.integers(len(city.buildings)))]
    prior = np.array([b.footprint.centroid.x, b.footprint.centroid.y]) + rng.uniform(-5, 5, 2)
    m = localize(patch.xyz_vehicle, city, prior, None, params).match
    accepted = m is not None and m.accepted
    return Outcome(f"other_city_{name}", accepted, float("nan"), m.reason if m else "no outline")


def run(trials: int, first_seed: int, params: LandingCheckParams | None = None) -> list[Outcome]:
    from benchmarks.landing_accuracy import OSM

    params = params or LandingCheckParams(filters=FilterParams())
    scene = AirborneScene.load("bgt")
    street = identical_street()
    others = {name: load_city(OSM[name]) for name in ("moscow", "singapore")}
    out: list[Outcome] = []
    for i in range(trials):
        rng = np.random.default_rng((first_seed + i, 36))
        out += delft_cases(scene, rng, params)
        out.append(street_case(street, rng, params))
        patch = draw_patch(scene, rng)
        out += [other_city_case(patch, name, city, rng, params) for name, city in others.items()]
    return out
