"""Stage I (sec. 2.5): the best view direction (alpha, beta) for a surface point.

``pso_view`` is the thesis's particle swarm: particles are (alpha, beta) at one radius
drawn per point; the update is eq. 2-4 applied to the two angles separately (the
thesis's simplified rule), beta wrapping around, alpha clamped to [0, alpha_max]; it stops
when the global best has not improved for ``stall_iterations`` or at ``iterations``. All
particles of an iteration are scored in one vectorized call. ``brute_force_view`` is the
baseline of sec. 2.5.4: rings 1/n rad apart in alpha, samples 1/n rad apart along each.

Fitness is eq. 2-3: without hazards the number of points imaged (``score_points`` says
which count, e.g. the still uncovered ones); with hazards the sum of distances to them.
A configuration that does not image its own point scores -1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planning.coverage.camera import imaged, place
from planning.coverage.hazard import KeepOut
from planning.coverage.horizon import Horizon
from planning.coverage.params import CameraParams, PsoParams
from planning.coverage.surface import SurfacePoints


@dataclass(frozen=True)
class View:
    target: int
    radius_m: float
    alpha: float
    beta: float
    fitness: float
    position_m: np.ndarray
    axis: np.ndarray
    evaluations: int


class ViewFitness:
    """Eq. 2-3 for configurations about one target. With ``altitude_m`` the camera flies at
    that height: the radius follows from alpha, and a configuration whose radius falls
    outside [R_min, R_max] is infeasible - level vantage points for a fixed-wing loop."""

    def __init__(
        self,
        surface: SurfacePoints,
        horizon: Horizon,
        cam: CameraParams,
        hazards_m=None,
        score_points=None,
        altitude_m: float | None = None,
        avoid_m=None,
        standoff_m: float = 50.0,
        keep_out: KeepOut | None = None,
    ):
        self.surface, self.horizon, self.cam = surface, horizon, cam
        self.hazards = (
            np.asarray(hazards_m, float).reshape(-1, 3) if hazards_m is not None and len(hazards_m) else None
        )
        self.score_points = score_points
        self.altitude_m = altitude_m
        # greedy coverage with hazards: a view's count loses up to half its worth as the
        # camera nears a hazard (exp(-d / standoff_m)), so coverage still comes first
        self.avoid = (
            np.asarray(avoid_m, float).reshape(-1, 3) if avoid_m is not None and len(avoid_m) else None
        )
        self.standoff_m = standoff_m
        self.keep_out = keep_out  # a camera position inside it is infeasible

    def radii(self, target: int, radius_m: float, alpha) -> np.ndarray:
        alpha = np.atleast_1d(np.asarray(alpha, float))
        if self.altitude_m is None:
            return np.full(len(alpha), radius_m)
        return (self.altitude_m - self.surface.xyz_m[target, 2]) / np.maximum(np.cos(alpha), 1e-6)

    def __call__(self, target: int, radius_m: float, alpha: np.ndarray, beta: np.ndarray):
        r = self.radii(target, radius_m, alpha)
        pos, axis = place(self.surface.xyz_m[target], r, alpha, beta, self.cam)
        own = imaged(pos, axis, self.surface, self.horizon, self.cam, np.array([target]))[:, 0]
        own &= (r >= self.cam.range_min_m) & (r <= self.cam.range_max_m)
        if self.keep_out is not None:
            own &= self.keep_out.outside(pos)
        f = np.full(len(r), -1.0)
        if not own.any():  # nothing to score (a keep-out can rule out a whole swarm)
            return f, pos, axis
        p, a = pos[own], axis[own]
        if self.hazards is not None:
            f[own] = np.linalg.norm(p[:, None, :] - self.hazards[None], axis=-1).sum(axis=1)
        else:
            got = (
                imaged(p, a, self.surface, self.horizon, self.cam, self.score_points)
                .sum(axis=1)
                .astype(float)
            )
            if self.avoid is not None:
                d = np.linalg.norm(p[:, None, :] - self.avoid[None], axis=-1).min(axis=1)
                got = got * (1 - 0.5 * np.exp(-d / self.standoff_m))
            f[own] = got
        return f, pos, axis


def pso_view(
    fitness: ViewFitness, target: int, radius_m: float, p: PsoParams, rng: np.random.Generator
) -> View:
    a_max = np.radians(fitness.cam.alpha_max_deg)
    x = np.column_stack([rng.uniform(0, a_max, p.particles), rng.uniform(0, 2 * np.pi, p.particles)])
    prev = x.copy()
    f, pos, axis = fitness(target, radius_m, x[:, 0], x[:, 1])
    pbest, pbest_f = x.copy(), f.copy()
    g = int(np.argmax(f))
    gbest, gbest_f, g_pos, g_axis = x[g].copy(), float(f[g]), pos[g], axis[g]
    evaluations, stall = p.particles, 0
    for _ in range(p.iterations - 1):
        r1, r2 = rng.random((p.particles, 2)), rng.random((p.particles, 2))
        d_pb, d_gb = pbest - x, gbest - x
        for d in (d_pb, d_gb):  # beta turns the short way round
            d[:, 1] = (d[:, 1] + np.pi) % (2 * np.pi) - np.pi
        v = p.inertia * (x - prev) + p.c_personal * r1 * d_pb + p.c_global * r2 * d_gb
        prev = x
        x = x + v
        x[:, 0] = np.clip(x[:, 0], 0, a_max)
        x[:, 1] %= 2 * np.pi
        f, pos, axis = fitness(target, radius_m, x[:, 0], x[:, 1])
        evaluations += p.particles
        better = f > pbest_f
        pbest[better], pbest_f[better] = x[better], f[better]
        g = int(np.argmax(pbest_f))
        if pbest_f[g] > gbest_f + 1e-9:
            gbest, gbest_f, stall = pbest[g].copy(), float(pbest_f[g]), 0
            g_r = fitness.radii(target, radius_m, gbest[0])[0]
            g_pos, g_axis = place(
                fitness.surface.xyz_m[target], np.array(g_r), gbest[0], gbest[1], fitness.cam
            )
        else:
            stall += 1
            if stall >= p.stall_iterations:
                break
    return View(
        target,
        float(fitness.radii(target, radius_m, gbest[0])[0]),
        float(gbest[0]),
        float(gbest[1]),
        gbest_f,
        np.asarray(g_pos),
        np.asarray(g_axis),
        evaluations,
    )


def brute_force_samples(n: int, alpha_max: float) -> np.ndarray:
    """(alpha, beta) rings 1/n rad apart, samples 1/n rad apart along each ring (sec. 2.5.4)."""
    out = []
    for a in np.arange(0.0, alpha_max + 1e-9, 1.0 / n):
        k = max(1, round(2 * np.pi * np.sin(a) * n))
        out.append(np.column_stack([np.full(k, a), np.arange(k) * 2 * np.pi / k]))
    return np.concatenate(out)


def brute_force_view(fitness: ViewFitness, target: int, radius_m: float, n: int) -> View:
    s = brute_force_samples(n, np.radians(fitness.cam.alpha_max_deg))
    f, pos, axis = fitness(target, radius_m, s[:, 0], s[:, 1])
    g = int(np.argmax(f))
    r = float(fitness.radii(target, radius_m, s[g, 0])[0])
    return View(target, r, float(s[g, 0]), float(s[g, 1]), float(f[g]), pos[g], axis[g], len(s))
