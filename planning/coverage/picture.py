"""A coverage plan drawn: the city, surface points by verified coverage, photo positions with
their view directions, and the loops - top-down and in 3D."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planning.atomic_file import atomic_path
from planning.city.model import City
from planning.coverage.plan import CoveragePlan

COLOURS = ["tab:blue", "tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive"]


def draw_coverage_plan(city: City, plan: CoveragePlan, path: str | Path, hazards_m=()) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    fig = plt.figure(figsize=(15, 7))
    top = fig.add_subplot(1, 2, 1)
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    s = plan.surface.xyz_m
    ok, unreachable = plan.covered, ~plan.reachable
    missed = ~ok & plan.reachable
    for poly in city.footprints:
        ring = np.asarray(poly.exterior.coords)
        top.fill(ring[:, 0], ring[:, 1], color="0.85", zorder=1)
    for mask, colour, label in (
        (ok, "tab:green", "covered"),
        (missed, "red", "missed"),
        (unreachable, "0.4", "unreachable"),
    ):
        if mask.any():
            top.scatter(s[mask, 0], s[mask, 1], s=2, c=colour, label=f"{label} ({int(mask.sum())})", zorder=2)
            ax3.scatter(s[mask, 0], s[mask, 1], s[mask, 2], s=1, c=colour)
    for i, u in enumerate(plan.uavs):
        c = COLOURS[i % len(COLOURS)]
        loop = np.vstack([u.loop.samples_m, u.loop.samples_m[:1]])
        top.plot(loop[:, 0], loop[:, 1], color=c, lw=1.5, label=f"UAV {i + 1}: {u.length_m:.0f} m", zorder=3)
        ax3.plot(loop[:, 0], loop[:, 1], loop[:, 2], color=c, lw=1.5)
        p = np.array([v.position_m for v in u.vantage_points])
        d = np.array([v.view_dir for v in u.vantage_points])
        if len(p):
            top.quiver(p[:, 0], p[:, 1], d[:, 0], d[:, 1], color=c, scale=25, width=0.003, zorder=4)
            ax3.quiver(p[:, 0], p[:, 1], p[:, 2], d[:, 0], d[:, 1], d[:, 2], length=5, color=c)
    h = np.asarray(hazards_m, float).reshape(-1, 3)
    if len(h):
        top.scatter(h[:, 0], h[:, 1], marker="X", s=80, c="black", label="hazard", zorder=5)
        ax3.scatter(h[:, 0], h[:, 1], h[:, 2], marker="X", s=60, c="black")
    top.set_aspect("equal")
    top.set_xlabel("east (m)")
    top.set_ylabel("north (m)")
    top.legend(loc="upper right", fontsize=7)
    top.set_title(f"verified coverage {plan.coverage_fraction:.1%} of the reachable surface", fontsize=10)
    ax3.set_xlabel("east (m)")
    ax3.set_ylabel("north (m)")
    ax3.set_zlabel("up (m)")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return path
