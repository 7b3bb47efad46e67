"""How far the roofs an airborne LiDAR sees overhang a map's footprints: the value of
``ContourParams.map_overhang_m`` for a map made of wall lines (BGT/BAG).

Run: .venv/bin/python scripts/measure_overhang.py [--map FILE] [--cloud FILE] [--crs EPSG:N]

The cloud must be georeferenced (here the Delft AHN3 block, in the map's frame, not a
drifted scan). Its roof outline goes through the landing check's own filter and contour
stages; each outline sample is paired with the nearest map edge sample facing the same
way within 1.5 m, and the signed distance along the map's outward normal is the
overhang (positive: the roof reaches past the mapped wall). The block is measured in two
halves (west and east of its middle) and whole, so one can see that the value is a
property of the map, not of a few houses.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from perception.cloud import read_cloud
from perception.contour import roof_boundaries
from perception.edges import from_map, from_segments
from perception.filters import filter_roofs
from perception.height_grid import HeightGrid
from perception.params import ContourParams, FilterParams
from perception.pipeline import point_spacing_m
from planning.city import load_city
from planning.geo import ProjectedToLocal

DATA = Path(__file__).resolve().parents[1] / "data"
PAIR_M = 1.5
AGREE_DEG = 30.0


def overhangs_m(xyz: np.ndarray, city, filters: FilterParams, contour: ContourParams) -> np.ndarray:
    """Signed distance of every roof-outline sample from its map edge, metres."""
    f = filter_roofs(xyz, filters)
    grid = HeightGrid(xyz, contour.probe_cell_m)
    edges = roof_boundaries(xyz[f.keep], f.cluster[f.keep], contour, None, grid=grid)
    gap = max(contour.thin_cell_m, point_spacing_m(xyz[f.keep]))
    scan = from_segments(edges, contour.resolution_m).pushed_out(contour.edge_offset_spacing_fraction * gap)
    bounds = (*xyz[:, :2].min(axis=0), *xyz[:, :2].max(axis=0))
    ref = from_map(city, bounds, contour.resolution_m, (filters.altitude_min_m, filters.altitude_max_m))
    d, j = cKDTree(ref.xy_m).query(scan.xy_m, distance_upper_bound=PAIR_M)
    ok = np.isfinite(d)
    jj = np.where(ok, j, 0)
    ok &= np.einsum("ij,ij->i", scan.normal, ref.normal[jj]) > np.cos(np.radians(AGREE_DEG))
    return np.einsum("ij,ij->i", ref.normal[jj[ok]], scan.xy_m[ok] - ref.xy_m[jj[ok]])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--map", default=DATA / "city3d" / "delft_3dfier_lod1.city.json")
    ap.add_argument("--cloud", default=DATA / "lidar" / "delft_ahn3_cropped_2.laz")
    ap.add_argument("--crs", default="EPSG:28992", help="the cloud's CRS")
    ap.add_argument("--band", default="2,20", help="roof altitude band, metres")
    args = ap.parse_args()
    city = load_city(args.map)
    cloud = read_cloud(args.cloud)
    xyz = ProjectedToLocal(args.crs, frame=city.frame).to_local(*cloud.xyz.T)
    lo, hi = (float(v) for v in args.band.split(","))
    filters, contour = FilterParams(altitude_min_m=lo, altitude_max_m=hi), ContourParams(map_overhang_m=0.0)
    mid = float(np.median(xyz[:, 0]))
    print(f"{'part':<6} {'samples':>8} {'median m':>9} {'p25 m':>7} {'p75 m':>7}")
    for name, part in (("west", xyz[:, 0] < mid), ("east", xyz[:, 0] >= mid), ("whole", slice(None))):
        off = overhangs_m(xyz[part], city, filters, contour)
        p25, p50, p75 = np.percentile(off, [25, 50, 75])
        print(f"{name:<6} {len(off):8d} {p50:9.3f} {p25:7.3f} {p75:7.3f}")


if __name__ == "__main__":
    main()
