"""Ranking perching spots: nearest to the target first, roof corners preferred (sec. 3.4).

A corner is easier to recognise from the air and to land on precisely, so a corner
within ``corner_preference_m`` of the nearest spot outranks it. Picks are kept at least
``min_separation_m`` apart so the top 3 are three real alternatives.
"""

from __future__ import annotations

import numpy as np

from planning.city.model import City
from planning.perch.params import PerchParams
from planning.perch.result import Perch


def rank_perches(
    city: City,
    positions: np.ndarray,
    buildings: np.ndarray,
    corners: np.ndarray,
    target_centre: np.ndarray,
    params: PerchParams,
) -> tuple[Perch, ...]:
    if not len(positions):
        return ()
    distance = np.linalg.norm(positions - target_centre, axis=1)
    score = distance - params.corner_preference_m * corners
    order = np.lexsort((distance, score))
    chosen: list[int] = []
    for i in order:
        if all(np.linalg.norm(positions[i] - positions[j]) >= params.min_separation_m for j in chosen):
            chosen.append(int(i))
            if len(chosen) == params.top_k:
                break
    return tuple(
        Perch(
            position_m=tuple(float(v) for v in positions[i]),
            distance_m=float(distance[i]),
            building_id=city.buildings[buildings[i]].id,
            building_index=int(buildings[i]),
            at_corner=bool(corners[i]),
        )
        for i in chosen
    )
