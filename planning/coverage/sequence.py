"""Stage II, the visiting order (sec. 2.6.3): closed tours through the vantage points.

Edge costs are 3D lengths, infinite where the climb or dive exceeds the UAV's limit.
``branch_and_bound_tour`` is the thesis's exact method (depth-first, bounded by the cost
so far plus every unvisited node's cheapest way out); it is exponential, so it is used up
to ``BNB_MAX_NODES``. Beyond, and for several UAVs (MTSP), Google OR-Tools' routing
solver (Apache-2.0): for one UAV the depot is a copy of the first point, so the closing
leg is part of the objective; for several, a dummy depot at zero cost opens the tours,
each UAV is a vehicle, a span cost on the longest tour balances them, and each tour is
closed into a loop afterwards (the closing legs are not optimized).
"""

from __future__ import annotations

import numpy as np

BNB_MAX_NODES = 10
BIG = 10**9


def edge_costs(points_m: np.ndarray, climb_max_deg: float) -> np.ndarray:
    d = points_m[:, None, :] - points_m[None, :, :]
    horiz = np.hypot(d[..., 0], d[..., 1])
    cost = np.linalg.norm(d, axis=-1)
    steep = np.abs(d[..., 2]) > horiz * np.tan(np.radians(climb_max_deg)) + 1e-9
    return np.where(steep, np.inf, cost)


def tour_length(cost: np.ndarray, tour: list[int]) -> float:
    if len(tour) < 2:
        return 0.0
    return float(sum(cost[tour[i], tour[(i + 1) % len(tour)]] for i in range(len(tour))))


def nearest_neighbour(cost: np.ndarray) -> list[int]:
    """A tour from point 0, always on to the cheapest point not yet visited."""
    n = len(cost)
    if n == 0:
        return []
    order, left = [0], set(range(1, n))
    while left:
        last = order[-1]
        j = min(left, key=lambda k: cost[last, k])
        order.append(j)
        left.remove(j)
    return order


def branch_and_bound_tour(cost: np.ndarray) -> tuple[list[int], float]:
    n = len(cost)
    if n <= 2:
        return list(range(n)), tour_length(cost, list(range(n)))
    cheapest_out = np.where(np.isfinite(cost), cost, np.inf)
    np.fill_diagonal(cheapest_out, np.inf)
    out_min = cheapest_out.min(axis=1)
    best = [np.inf, None]

    def visit(path, visited, length):
        if length + out_min[~visited].sum() >= best[0]:
            return
        if len(path) == n:
            total = length + cost[path[-1], path[0]]
            if total < best[0]:
                best[0], best[1] = total, list(path)
            return
        last = path[-1]
        for j in np.argsort(cost[last]):
            if not visited[j] and np.isfinite(cost[last, j]):
                visited[j] = True
                path.append(int(j))
                visit(path, visited, length + cost[last, j])
                path.pop()
                visited[j] = False

    visited = np.zeros(n, bool)
    visited[0] = True
    visit([0], visited, 0.0)
    if best[1] is None:
        return [], np.inf
    return best[1], float(best[0])


def ortools_tours(
    cost: np.ndarray, vehicles: int, time_limit_s: float = 2.0, points_m: np.ndarray | None = None
) -> list[list[int]]:
    """Open tours (depot removed) for ``vehicles`` UAVs, balanced by a span cost.

    For several UAVs, two searches of ``time_limit_s`` each, compared as the loops the
    fleet flies (``_closed_lengths``: the longest, then the total). One starts from the
    cheapest arc out of each route's end, as one UAV's does; it fills the UAVs one after
    another, and in its seconds the local search rarely moves work to the others (on a
    Moscow district's 348 vantage points for 4 UAVs it left two of them one point each,
    the longest loop 3,136 m). The other starts from ``points_m`` split by k-means into
    one group per UAV, each in nearest-neighbour order (1,513 m there; on random 170- and
    250-point 4-UAV sets 35-48 % shorter). For 2 UAVs either wins on some sets."""
    from ortools.constraint_solver import routing_enums_pb2

    first = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    if vehicles == 1:
        return _routed(cost, 1, time_limit_s, first)
    tried = [_routed(cost, vehicles, time_limit_s, first)]
    if points_m is not None and (start := _grouped_start(cost, points_m, vehicles)) is not None:
        tried.append(_routed(cost, vehicles, time_limit_s, start=start))
    found = [tours for tours in tried if tours]
    return min(found, key=lambda tours: _closed_lengths(cost, tours)) if found else []


def _grouped_start(cost: np.ndarray, points_m: np.ndarray, vehicles: int) -> list[list[int]] | None:
    """One route per UAV: k-means groups of the points (seeded: the same start every run),
    each in nearest-neighbour order; None if a group came out empty."""
    import warnings

    from scipy.cluster.vq import kmeans2

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # an empty group is answered below
        _, label = kmeans2(np.asarray(points_m, float)[:, :2], vehicles, seed=0, minit="++")
    groups = [np.flatnonzero(label == k) for k in range(vehicles)]
    if any(not len(g) for g in groups):
        return None
    return [[int(g[i]) for i in nearest_neighbour(cost[np.ix_(g, g)])] for g in groups]


def _routed(
    cost: np.ndarray, vehicles: int, time_limit_s: float, first_solution=None, start=None
) -> list[list[int]]:
    """The open tours of one OR-Tools search, from ``first_solution`` (a strategy) or from
    the routes ``start``; [] when it finds none."""
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    n = len(cost)
    scale = 100.0  # OR-Tools wants integers: centimetres
    c = np.where(np.isfinite(cost), np.round(cost * scale), BIG).astype(np.int64)
    if vehicles == 1:  # one closed tour: point 0 is its own depot, the closing leg counts
        full = np.zeros((n + 1, n + 1), np.int64)
        full[1:, 1:] = c
        full[0, 1:] = BIG
        full[0, 1] = 0
        full[1:, 0] = c[:, 0]
        full[1, 0] = BIG
    else:  # several: a dummy depot at zero cost opens the tours; each is closed afterwards
        full = np.zeros((n + 1, n + 1), np.int64)
        full[1:, 1:] = c
    manager = pywrapcp.RoutingIndexManager(n + 1, vehicles, 0)
    routing = pywrapcp.RoutingModel(manager)
    # handed over as a matrix: a Python callback would be called for every arc looked at
    cb = routing.RegisterTransitMatrix(full.tolist())
    routing.SetArcCostEvaluatorOfAllVehicles(cb)
    if vehicles > 1:
        routing.AddDimension(cb, 0, int(min(full.sum(), 2**62)), True, "length")
        routing.GetDimensionOrDie("length").SetGlobalSpanCostCoefficient(100)
        for v in range(vehicles):  # every UAV flies: at least one vantage point each
            routing.solver().Add(routing.NextVar(routing.Start(v)) != routing.End(v))
    search = pywrapcp.DefaultRoutingSearchParameters()
    search.local_search_metaheuristic = routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    search.time_limit.FromMilliseconds(int(time_limit_s * 1000))
    if start is None:
        search.first_solution_strategy = first_solution
        sol = routing.SolveWithParameters(search)
    else:
        routing.CloseModelWithParameters(search)
        initial = routing.ReadAssignmentFromRoutes([[i + 1 for i in r] for r in start], True)
        sol = routing.SolveFromAssignmentWithParameters(initial, search) if initial is not None else None
    if sol is None:
        return []
    tours = []
    for v in range(vehicles):
        idx, tour = routing.Start(v), []
        while not routing.IsEnd(idx):
            node = manager.IndexToNode(idx)
            if node:
                tour.append(node - 1)
            idx = sol.Value(routing.NextVar(idx))
        tours.append(tour)
    return tours


def _closed_lengths(cost: np.ndarray, tours: list[list[int]]) -> tuple[float, float]:
    """(longest, total) of the tours closed into loops, a leg past the climb limit at BIG:
    what the fleet flies, by which the searches' answers are compared."""
    c = np.where(np.isfinite(cost), cost, BIG)
    loops = [tour_length(c, t) for t in tours]
    return max(loops), sum(loops)


def plan_tours(points_m: np.ndarray, vehicles: int, climb_max_deg: float) -> tuple[list[list[int]], str]:
    cost = edge_costs(points_m, climb_max_deg)
    if vehicles == 1 and len(points_m) <= BNB_MAX_NODES:
        tour, _ = branch_and_bound_tour(cost)
        if tour:
            return [tour], "branch and bound (exact)"
    tours = ortools_tours(cost, vehicles, min(2.0, 0.2 + 0.02 * len(points_m)), points_m)
    return tours, "OR-Tools routing (guided local search)"
