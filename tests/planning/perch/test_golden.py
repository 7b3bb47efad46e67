"""A worked example computed by hand, in the shape of thesis fig. 3.6.

Roof A spans x -20..20, y 20..30 at 10 m; shrunk by d_s = 1 m its south edge runs at
y = 21 from x = -19 to 19, raised to z = 10.5. The POI is at (0, 0, 2). A 20 m wall B
over x -2..2, y 8..10 hides every edge point whose sight line crosses it: at y = 8 the
line is at x * 8/21, so |x| <= 2 * 21/8 = 5.25 is blocked. The roof's own parapet hides
points further back: at y = 20 the line is at z = 2 + 8.5 * 20/y >= 10 only for
y <= 21.25, so the east and west edges are visible from y = 21 to 21.25.
"""

import numpy as np
import pytest

from planning.errors import InputError, NoSolutionError
from planning.perch import Foi, PerchParams, Poi, plan_perch
from tests.planning.synthetic import box_building, city_of

CITY = city_of([box_building(0, 0, 25, 40, 10, 10.0), box_building(1, 0, 9, 4, 2, 20.0)])
POI = Poi((0.0, 0.0, 2.0))


def _portions(plan):
    return sorted(
        (tuple(np.round(np.minimum(s[0], s[1])[:2], 3)), tuple(np.round(np.maximum(s[0], s[1])[:2], 3)))
        for s in plan.feasible_edges_m
    )


def test_poi_visible_portions_match_the_hand_computation():
    plan = plan_perch(CITY, POI)
    assert _portions(plan) == [
        ((-19.0, 21.0), (-19.0, 21.25)),
        ((-19.0, 21.0), (-5.25, 21.0)),
        ((5.25, 21.0), (19.0, 21.0)),
        ((19.0, 21.0), (19.0, 21.25)),
    ]
    best = plan.perches[0]
    # nearest visible spot: 0.25 m (the visibility margin) beyond the wall's shadow
    assert best.position_m == pytest.approx((-5.5, 21.0, 10.5)) or best.position_m == pytest.approx(
        (5.5, 21.0, 10.5)
    )
    assert len(plan.perches) == 3
    assert plan.counts["rejected_small_roof"] == 1  # wall B is 8 m^2 < 9 m^2


def test_range_limits_the_portions():
    # sqrt(x^2 + 21^2 + 8.5^2) <= 30  ->  |x| <= 19.64 ... with range 25: |x| <= 11.97
    plan = plan_perch(CITY, POI, PerchParams(camera_range_m=25.0))
    xs = plan.feasible_edges_m[:, :, 0]
    assert np.abs(xs).max() == pytest.approx(np.sqrt(25**2 - 21**2 - 8.5**2), abs=1e-6)


def test_corner_preference_and_top_k():
    plan = plan_perch(CITY, POI, PerchParams(corner_preference_m=100.0, top_k=2))
    assert len(plan.perches) == 2 and all(p.at_corner for p in plan.perches)


def test_foi_on_the_ground_in_front_of_the_roof():
    # beyond y = 0 so that A's own parapet does not hide it (see the module docstring)
    foi = Foi(((-12.0, -6.0, 0.0), (-8.0, -6.0, 0.0), (-8.0, -2.0, 0.0), (-12.0, -2.0, 0.0)))
    plan = plan_perch(CITY, foi, PerchParams(edge_step_m=0.5))
    assert plan.target_kind == "h-foi"
    assert len(plan.feasible_points_m) > 0
    # every feasible point is on the south edge (the only one facing down onto the FOI)
    assert np.allclose(plan.feasible_points_m[:, 1], 21.0)


def test_errors_name_what_is_wrong():
    with pytest.raises(InputError, match="outside the map"):
        plan_perch(CITY, Poi((500.0, 0.0, 0.0)))  # beyond the extent + 50 m
    with pytest.raises(InputError, match="inside building b0"):
        plan_perch(CITY, Poi((0.0, 25.0, 5.0)))
    with pytest.raises(NoSolutionError, match="no feasible perch"):
        plan_perch(CITY, Poi((0.0, 15.0, 2.0)), PerchParams(camera_range_m=5.0))
    with pytest.raises(InputError, match="faces into building b0"):
        # a v-FOI on A's south wall listed clockwise: its normal points into A
        plan_perch(CITY, Foi(((-2.0, 20.0, 1.0), (-2.0, 20.0, 4.0), (2.0, 20.0, 4.0), (2.0, 20.0, 1.0))))
    with pytest.raises(InputError, match="not planar"):
        Foi(((0, 0, 0), (1, 0, 0), (1, 1, 5), (0, 1, 0)))
