"""Exclusion circles round the hazards that the coverage missions themselves keep out of.

A fence circle is a vertical cylinder: an autopilot that finds itself inside one breaches
its fence (RTL, or what FENCE_ACTION says) in the middle of the mission. A circle sized by
a default (15 m) round a hazard the loop passes 4.6 m from would do exactly that. So each
circle is sized from the legs the missions actually fly (the straight lines between their
waypoints, the DO_JUMP back to the loop's start and the climb-out from home included):

- with a keep-out the operator asked for (``[coverage] hazard_keep_out_m``), the planner has
  kept the loops outside it, and it is checked here on the legs before anything is written:
  a leg inside it is an error;
- without one (the thesis's hazards are threats whose exposure is minimized, not no-fly
  zones), the circle is what the legs keep, less ``KEEP_OUT_MARGIN_M``; a hazard the loops
  pass over (closer than that) cannot be held by a cylinder and gets no circle, said aloud.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from missions.items import Mission
from missions.mavlink_enums import mavlink
from planning.coverage.hazard import KEEP_OUT_MARGIN_M
from planning.errors import NoSolutionError
from planning.geo import LocalFrame

MIN_CIRCLE_M = 2.0  # a smaller exclusion circle protects nothing a fixed-wing can hold to


@dataclass(frozen=True)
class HazardCircle:
    centre_m: tuple[float, float]  # local east, north
    radius_m: float
    closest_m: float  # the closest any mission's leg comes, horizontally


def flown_legs(mission: Mission, frame: LocalFrame) -> np.ndarray:
    """(L, 2, 2) local east-north segments the vehicle flies: home to each navigation
    waypoint in turn; a DO_JUMP flies back to the waypoint it targets."""
    points: list[np.ndarray] = []
    legs: list[tuple[np.ndarray, np.ndarray]] = []
    at_item: dict[int, np.ndarray] = {}
    if mission.home is not None:
        points.append(frame.to_local(mission.home[0], mission.home[1], 0.0)[:2])
    for k, it in enumerate(mission.items):
        if it.command == mavlink.MAV_CMD_DO_JUMP:
            target = next((at_item[j] for j in sorted(at_item) if j >= int(it.param1)), None)
            if target is not None and points:
                legs.append((points[-1], target))
                points.append(target)
            continue
        if it.has_position and it.name.startswith("NAV_"):
            p = np.asarray(frame.to_local(it.lat_deg, it.lon_deg, 0.0)[:2], float)
            at_item[k] = p
            if points:
                legs.append((points[-1], p))
            points.append(p)
    return np.array(legs, float).reshape(-1, 2, 2)


def closest_approach_m(legs: np.ndarray, centre_xy) -> float:
    """The horizontal distance from ``centre_xy`` to the nearest of ``legs``."""
    if not len(legs):
        return float("inf")
    a, b = legs[:, 0], legs[:, 1]
    ab = b - a
    t = np.clip(
        np.einsum("ij,ij->i", np.asarray(centre_xy) - a, ab) / np.maximum((ab**2).sum(1), 1e-12), 0, 1
    )
    return float(np.min(np.linalg.norm(a + t[:, None] * ab - centre_xy, axis=1)))


def hazard_circles(
    missions: list[Mission], hazards_m, frame: LocalFrame, keep_out_m: float
) -> tuple[list[HazardCircle], list[str]]:
    """One circle per hazard the legs keep out of, and a note for each hazard without one.

    Raises ``NoSolutionError`` when a keep-out was asked for and a leg enters it."""
    legs = [flown_legs(m, frame) for m in missions]
    circles, notes = [], []
    for h in np.asarray(hazards_m, float).reshape(-1, 3):
        centre = (float(h[0]), float(h[1]))
        per_uav = [closest_approach_m(leg, centre) for leg in legs]
        closest = min(per_uav, default=float("inf"))
        where = f"hazard at ({h[0]:g}, {h[1]:g}, {h[2]:g}) m"
        if keep_out_m > 0:
            if closest < keep_out_m:
                uav = int(np.argmin(per_uav)) + 1
                raise NoSolutionError(
                    f"UAV {uav}'s mission passes {closest:.1f} m from the {where}, inside its "
                    f"{keep_out_m:g} m keep-out; nothing was written"
                )
            circles.append(HazardCircle(centre, keep_out_m, closest))
            notes.append(
                f"{where}: exclusion circle {keep_out_m:g} m (the keep-out); the loops keep {closest:.1f} m"
            )
            continue
        radius = min(closest - KEEP_OUT_MARGIN_M, 10_000.0)
        if radius < MIN_CIRCLE_M:
            notes.append(
                f"{where}: the loops pass {closest:.1f} m from it, over or beside it; a fence circle"
                " cannot hold that, so none is written (set [coverage] hazard_keep_out_m to plan round it)"
            )
            continue
        circles.append(HazardCircle(centre, round(radius, 1), closest))
        notes.append(f"{where}: exclusion circle {radius:.1f} m; the loops keep {closest:.1f} m")
    return circles, notes
