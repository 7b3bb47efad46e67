"""Coverage-planning parameters; defaults are the thesis's tables 2.1, 2.7 and 2.8."""

from __future__ import annotations

from dataclasses import dataclass, field

from planning.errors import InputError


@dataclass(frozen=True)
class CameraParams:
    """Sec. 2.3.2, table 2.1: AOV 45 deg, range 10-300 m, elevation (from the zenith of the
    surface point) up to 50 deg, theta_0 = 3 deg off the edge of the view."""

    aov_deg: float = 45.0
    range_min_m: float = 10.0
    range_max_m: float = 300.0
    alpha_max_deg: float = 50.0
    theta0_deg: float = 3.0
    # a surface seen closer than this to edge-on is not imaged usefully
    incidence_max_deg: float = 80.0


@dataclass(frozen=True)
class PsoParams:
    """Sec. 2.5.2, table 2.1: 50 particles, 50 iterations, stop after 10 flat iterations."""

    particles: int = 50
    iterations: int = 50
    stall_iterations: int = 10
    inertia: float = 0.6
    c_personal: float = 1.4
    c_global: float = 1.4
    # the thesis draws one radius per surface point in [R_min, R_max]; this caps the draw
    radius_max_m: float = 60.0


@dataclass(frozen=True)
class UavParams:
    """Tables 2.7/2.8: climb/dive 30-45 deg, minimum turn radius 10 m (45 in table 2.8)."""

    turn_radius_min_m: float = 10.0
    climb_max_deg: float = 30.0
    airspeed_m_s: float = 15.0
    clearance_m: float = 5.0  # from every building and the terrain
    altitude_min_m: float = 10.0
    separation_m: float = 10.0  # several UAVs fly loops this many metres of altitude apart


@dataclass(frozen=True)
class GaParams:
    """Sec. 2.6.2, table 2.7: 10 % mutation, 600 offspring."""

    mutation: float = 0.1
    offspring: int = 600
    population: int = 40


@dataclass(frozen=True)
class CoverageParams:
    camera: CameraParams = field(default_factory=CameraParams)
    pso: PsoParams = field(default_factory=PsoParams)
    uav: UavParams = field(default_factory=UavParams)
    ga: GaParams = field(default_factory=GaParams)
    horizon_step_deg: float = 3.0  # direction bins of the per-point visibility map
    hazard_fitness: str = "min_distance"  # or "exposure" (eq. 2-6, both variants)
    selector: str = "setcover"  # or "ga"
    seed: int = 0
    # the height greedy views fly at; None: clear of the tallest building by 2 x clearance
    cruise_altitude_m: float | None = None

    def __post_init__(self) -> None:
        if self.selector not in ("setcover", "ga"):
            raise InputError(f"selector {self.selector!r} is not setcover or ga")
        if self.hazard_fitness not in ("min_distance", "exposure"):
            raise InputError(f"hazard_fitness {self.hazard_fitness!r} is not min_distance or exposure")
        if not self.horizon_step_deg > 0:
            raise InputError(f"horizon_step_deg must be positive, got {self.horizon_step_deg}")
