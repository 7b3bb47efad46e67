"""Coverage-planning parameters; defaults are the thesis's tables 2.1, 2.7 and 2.8."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from planning.errors import InputError
from planning.param_bounds import Bounded, within


@dataclass(frozen=True)
class CameraParams(Bounded):
    """Sec. 2.3.2, table 2.1: AOV 45 deg, range 10-300 m, elevation (from the zenith of the
    surface point) up to 50 deg, theta_0 = 3 deg off the edge of the view."""

    aov_deg: float = within(45.0, 1, 179)
    range_min_m: float = within(10.0, 0, 10000)
    range_max_m: float = within(300.0, 1, 10000)
    alpha_max_deg: float = within(50.0, 0, 90)
    theta0_deg: float = within(3.0, 0, 45)
    # a surface seen closer than this to edge-on is not imaged usefully
    incidence_max_deg: float = within(80.0, 0, 90)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.range_min_m < self.range_max_m:
            raise InputError(f"range_min_m {self.range_min_m} must be below range_max_m {self.range_max_m}")


@dataclass(frozen=True)
class PsoParams(Bounded):
    """Sec. 2.5.2, table 2.1: 50 particles, 50 iterations, stop after 10 flat iterations."""

    particles: int = within(50, 1, 10000)
    iterations: int = within(50, 1, 10000)
    stall_iterations: int = within(10, 1, 10000)
    inertia: float = within(0.6, 0, 2)
    c_personal: float = within(1.4, 0, 10)
    c_global: float = within(1.4, 0, 10)
    # the thesis draws one radius per surface point in [R_min, R_max]; this caps the draw
    radius_max_m: float = within(60.0, 1, 10000)


@dataclass(frozen=True)
class UavParams(Bounded):
    """Tables 2.7/2.8: climb/dive 30-45 deg, minimum turn radius 10 m (45 in table 2.8)."""

    turn_radius_min_m: float = within(10.0, 1, 5000)
    climb_max_deg: float = within(30.0, 1, 89)
    airspeed_m_s: float = within(15.0, 1, 300)
    clearance_m: float = within(5.0, 0, 1000)  # from every building and the terrain
    altitude_min_m: float = within(10.0, 0, 10000)
    separation_m: float = within(10.0, 0, 1000)  # several UAVs fly loops this many metres of altitude apart


@dataclass(frozen=True)
class GaParams(Bounded):
    """Sec. 2.6.2, table 2.7: 10 % mutation, 600 offspring."""

    mutation: float = within(0.1, 0, 1)
    offspring: int = within(600, 1, 1000000)
    population: int = within(40, 2, 100000)


class Selector(StrEnum):
    """Stage II: the exact set cover (greedy beyond its size) or the thesis's GA."""

    SET_COVER = "setcover"
    GA = "ga"


class HazardFitness(StrEnum):
    """Eq. 2-6's two variants: the closest approach to a hazard, or the summed exposure."""

    MIN_DISTANCE = "min_distance"
    EXPOSURE = "exposure"


def _member(vocabulary: type[StrEnum], name: str, value) -> StrEnum:
    try:
        return vocabulary(value)
    except ValueError:
        options = " or ".join(m.value for m in vocabulary)
        raise InputError(f"{name} {value!r} is not {options}") from None


@dataclass(frozen=True)
class CoverageParams(Bounded):
    camera: CameraParams = field(default_factory=CameraParams)
    pso: PsoParams = field(default_factory=PsoParams)
    uav: UavParams = field(default_factory=UavParams)
    ga: GaParams = field(default_factory=GaParams)
    horizon_step_deg: float = within(3.0, 0.1, 90)  # direction bins of the per-point visibility map
    hazard_fitness: HazardFitness = HazardFitness.MIN_DISTANCE
    selector: Selector = Selector.SET_COVER
    seed: int = within(0, 0, 9223372036854775807)
    # a hard keep-out: no loop comes horizontally closer to a hazard than this, and the
    # fence's exclusion circle is this big (0: the thesis's hazards, whose exposure is
    # minimized; the circle is then sized to what the loops keep)
    hazard_keep_out_m: float = within(0.0, 0, 5000)
    # the height greedy views fly at; None: clear of the tallest building by 2 x clearance
    cruise_altitude_m: float | None = within(None, 1, 10000)
    # the loop flown: one twice as long must image this many percent more (``loop_choice``)
    loop_doubling_gain_pct: float = within(0.5, 0, 100)

    def __post_init__(self) -> None:
        super().__post_init__()
        # a plain string from code (a test, the TUI's form) is held to the vocabulary too
        object.__setattr__(self, "selector", _member(Selector, "selector", self.selector))
        object.__setattr__(
            self, "hazard_fitness", _member(HazardFitness, "hazard_fitness", self.hazard_fitness)
        )
