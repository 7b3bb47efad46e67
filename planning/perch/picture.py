"""The perch plan as a picture an operator would show: roofs by height, edges, spots, target."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import shapely
from matplotlib.collections import LineCollection, PolyCollection

from planning.atomic_file import atomic_path
from planning.city.model import City
from planning.perch.result import PerchPlan
from planning.perch.target import Target


def draw_perch_plan(
    city: City,
    target: Target,
    plan: PerchPlan,
    path: str | Path,
    *,
    camera_range_m: float,
    view_radius_m: float | None = None,
) -> Path:
    """The plan over the map, with the camera's range around the target (the circle
    perches must lie in: ``PerchParams.camera_range_m``)."""
    path = Path(path)
    centre = target.centre_m
    radius = view_radius_m or max(
        60.0,
        1.3
        * float(
            np.max(
                np.linalg.norm(
                    np.concatenate([plan.candidate_edges.a, plan.candidate_edges.b])[:, :2] - centre[:2],
                    axis=1,
                ),
                initial=50.0,
            )
        ),
    )
    fig, ax = plt.subplots(figsize=(9, 8), dpi=120)
    window = shapely.box(centre[0] - radius, centre[1] - radius, centre[0] + radius, centre[1] + radius)
    idx = city.tree.query(window, predicate="intersects")
    polys = [np.asarray(city.footprints[i].exterior.coords)[:, :2] for i in idx]
    tops = city.top_m[idx]
    coll = PolyCollection(polys, array=tops, cmap="viridis", edgecolors="#333333", linewidths=0.4)
    ax.add_collection(coll)
    fig.colorbar(coll, ax=ax, label="roof height (m)", shrink=0.8)
    ce = plan.candidate_edges
    ax.add_collection(
        LineCollection(
            np.stack([ce.a[:, :2], ce.b[:, :2]], axis=1),
            colors="#22cc22",
            linewidths=1.0,
            label="candidate edges",
        )
    )
    if len(plan.feasible_edges_m):
        ax.add_collection(
            LineCollection(
                plan.feasible_edges_m[:, :, :2], colors="#1f4fff", linewidths=2.4, label="feasible edges"
            )
        )
    if len(plan.candidate_points_m):
        ax.scatter(*plan.candidate_points_m[:, :2].T, s=2, c="#22cc22", label="candidate points")
    if len(plan.feasible_points_m):
        ax.scatter(*plan.feasible_points_m[:, :2].T, s=4, c="#1f4fff", label="feasible points")
    circle = plt.Circle(centre[:2], camera_range_m, fill=False, ls="--", color="black", lw=0.8)
    ax.add_patch(circle)
    pts = target.points_m
    if len(pts) == 1:
        ax.plot(*pts[0, :2], marker="*", ms=16, color="red", label=f"target ({target.kind.upper()})")
    else:
        ring = np.vstack([pts, pts[:1]])
        ax.plot(ring[:, 0], ring[:, 1], color="red", lw=2.5, label=f"target ({target.kind.upper()})")
    _draw_perches(ax, plan)
    ax.set_xlim(centre[0] - radius, centre[0] + radius)
    ax.set_ylim(centre[1] - radius, centre[1] + radius)
    ax.set_aspect("equal")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(
        f"Perch plan: {len(plan.perches)} best of {plan.counts.get('candidate_edges', 0)} "
        f"candidate edges, {plan.timing_s['total'] * 1000:.1f} ms"
    )
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp)
    plt.close(fig)
    return path


def _draw_perches(ax, plan: PerchPlan) -> None:
    """Each perch, numbered by rank, and the ranked list in the corner."""
    lines = []
    for rank, p in enumerate(plan.perches, 1):
        ax.plot(p.position_m[0], p.position_m[1], marker="s", ms=9, mfc="none", mec="red", mew=2)
        ax.annotate(
            str(rank),
            p.position_m[:2],
            xytext=(4 + 9 * (rank - 1), 7),
            textcoords="offset points",
            color="red",
            fontsize=9,
            weight="bold",
        )
        corner = ", corner" if p.at_corner else ""
        lines.append(f"#{rank}  {p.distance_m:.1f} m, roof {p.position_m[2]:.1f} m{corner}")
    ax.text(
        0.99,
        0.99,
        "\n".join(lines),
        transform=ax.transAxes,
        ha="right",
        va="top",
        fontsize=8,
        bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "red"},
    )
