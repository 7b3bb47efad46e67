"""The city model: buildings as extruded footprints, terrain and hazards, and its loaders."""

from planning.city.load import load_city
from planning.city.model import Building, City, Hazard, LoadReport, Terrain

__all__ = ["Building", "City", "Hazard", "LoadReport", "Terrain", "load_city"]
