"""What the Landing tab shows once a perch-and-stare has ended: the outcome and why, the
match and the zone the descent rested on, where the vehicle came down (the GCS's estimate
through the match, and the truth where the session has one: the simulator's), the time in
each stage, and the files the run left. Pure text from a ``ProcedureResult``, so the pane,
the log and a test read the same lines."""

from __future__ import annotations

import math

import numpy as np

OUTCOME_STYLE = {"perching": "b green", "aborted": "b yellow", "taken_over": "b yellow"}


def match_line(match: dict | None) -> str:
    if match is None:
        return "match: none (the scan showed no roof outline)"
    verdict = "accepted" if match.get("accepted") else f"rejected ({match.get('reason', '')})"
    return (
        f"match: r_pa {match['r_pa']:.0%}, r_fspd {match['r_fspd']:.0%}, yaw {match['yaw_deg']:.1f} deg,"
        f" {verdict}"
    )


def zone_line(zone: dict | None) -> str:
    if zone is None:
        return "zone: not checked"
    return (
        f"zone: inclination {zone['inclination_deg']:.1f} deg, roughness {zone['roughness_mm']:.0f} mm,"
        f" {zone['reason']}"
    )


def descent_line(result, truth_map_m=None) -> str:
    """Where it came down, against the zone centre: the estimate, and the truth if known."""
    centre = result.zone_centre_map_m
    if result.landed_map_m is None or centre is None:
        return "descent: none"
    off = float(np.hypot(*(np.asarray(result.landed_map_m[:2]) - np.asarray(centre[:2]))))
    line = f"descent: landed {off:.2f} m from the zone centre (the GCS's estimate, through the match)"
    if truth_map_m is not None and all(map(math.isfinite, truth_map_m[:2])):
        error = float(np.hypot(*(np.asarray(truth_map_m[:2]) - np.asarray(centre[:2]))))
        line += f"; landed error {error:.2f} m (the simulator's truth)"
    return line


def stages_line(state_s: dict[str, float]) -> str:
    return "stages (s): " + ", ".join(f"{k} {v:.1f}" for k, v in state_s.items())


def outcome_text(result, files: dict[str, str] | None = None, truth_map_m=None) -> str:
    """The lines of the ended run; ``truth_map_m``: where the vehicle truly is (map frame)."""
    style = OUTCOME_STYLE.get(str(result.outcome), "b red")
    lines = [f"[{style}]{str(result.outcome).upper()}[/]: {result.reason}"]
    if result.perch_rank is not None:
        lines += [match_line(result.match), zone_line(result.zone), descent_line(result, truth_map_m)]
    if result.state_s:
        lines.append(stages_line(result.state_s))
    if files:
        lines.append("files: " + ", ".join(files.values()))
    return "\n".join(lines)
