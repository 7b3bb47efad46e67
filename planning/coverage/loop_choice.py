"""Which of a tour's flyable loops a UAV flies: coverage weighed against the loop's length.

A continuous-coverage UAV flies its loop over and over, so the loop's length is the revisit
period of every point on it (length / airspeed). The old rule kept the shortest loop
within half a percent of the best coverage, which let a loop five times longer win for
half a percent (Moscow: 36 km against 6.7 km). Here a loop's worth is the percentage of
the tour's best count it images, less ``doubling_gain_pct`` for every doubling of its
length: a loop twice as long is flown only if it images that much more. Log-length keeps
the rule the same at every scale (a 1 km and a 10 km tour trade alike).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

# loops whose worth is this close to the best are equally good: among them the safest
# (with hazards) is flown
WORTH_SLACK_PCT = 0.5


def loop_worth(imaged: Sequence[int], lengths_m: Sequence[float], doubling_gain_pct: float) -> np.ndarray:
    """Per loop: the percentage of the best count it images, less ``doubling_gain_pct``
    per doubling of its length over the shortest."""
    n = np.asarray(imaged, float)
    length = np.maximum(np.asarray(lengths_m, float), 1e-6)
    pct = 100.0 * n / max(float(n.max()), 1.0)
    return pct - doubling_gain_pct * np.log2(length / length.min())


def choose_loop(
    imaged: Sequence[int],
    lengths_m: Sequence[float],
    doubling_gain_pct: float,
    hazard_rank: Sequence[float] | None = None,
) -> int:
    """The index of the loop to fly: the worthiest; with hazards (``hazard_rank``, lower is
    safer) the safest of those within ``WORTH_SLACK_PCT`` of it. Ties go to the shorter."""
    worth = loop_worth(imaged, lengths_m, doubling_gain_pct)
    if hazard_rank is None:
        order = np.lexsort((np.asarray(lengths_m, float), -worth))
        return int(order[0])
    good = np.flatnonzero(worth >= worth.max() - WORTH_SLACK_PCT)
    rank = np.asarray(hazard_rank, float)[good]
    return int(good[np.lexsort((np.asarray(lengths_m, float)[good], rank))[0]])
