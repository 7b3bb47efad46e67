"""Offline perch-spot selection on roof edges (thesis chapter 3): POI, h-FOI and v-FOI."""

from planning.perch.params import PerchParams
from planning.perch.planner import plan_perch
from planning.perch.result import Perch, PerchPlan
from planning.perch.target import Foi, Poi, Target

__all__ = ["Foi", "Perch", "PerchParams", "PerchPlan", "Poi", "Target", "plan_perch"]
