"""The landing check as a picture: the scan by height, its roof outlines, the matched map
outline over it, the zones and the verdict."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import shapely
from matplotlib.collections import LineCollection

from perception.pipeline import LandingReport
from planning.atomic_file import atomic_path
from planning.city.model import City


def draw_landing_report(xyz: np.ndarray, report: LandingReport, city: City, path) -> Path:
    path = Path(path)
    fig, ax = plt.subplots(figsize=(9, 8), dpi=110)
    step = max(1, len(xyz) // 60000)
    sc = ax.scatter(xyz[::step, 0], xyz[::step, 1], c=xyz[::step, 2], s=1, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="height (m)", shrink=0.8)
    if len(report.edges_cloud):
        ax.add_collection(
            LineCollection(report.edges_cloud, colors="orange", linewidths=1.2, label="roof outlines")
        )
    m = report.match
    if m is not None and m.posed:
        # the map's footprints near the match, brought into the cloud frame
        lo, hi = xyz[:, :2].min(axis=0), xyz[:, :2].max(axis=0)
        corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
        in_map = m.to_map(corners)
        for i in city.tree.query(shapely.Polygon(in_map), predicate="intersects"):
            ring = m.to_cloud(np.asarray(city.footprints[i].exterior.coords)[:, :2])
            ax.plot(ring[:, 0], ring[:, 1], color="red" if m.accepted else "grey", lw=0.9)
    for z in report.zones:
        ring = np.vstack([z.corners_cloud, z.corners_cloud[:1]])
        ax.plot(ring[:, 0], ring[:, 1], color="lime" if z.feasible else "magenta", lw=2.2)
        ax.annotate(f"zone {z.index}", z.corners_cloud.mean(axis=0), color="white", fontsize=8, weight="bold")
    title = "LAND" if report.land else "DO NOT LAND"
    ax.set_title(f"{title}: {report.reason}"[:110], fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlabel("x, vehicle frame (m)")
    ax.set_ylabel("y, vehicle frame (m)")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)
    plt.close(fig)
    return path
