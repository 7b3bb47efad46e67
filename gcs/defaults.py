"""The bundled defaults that let every command run on a fresh machine with no arguments."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

# the bundled data is a package of its own (setup.py maps data/ to vantage_data): the
# checkout's data/ in an editable install, the wheel's copy in site-packages otherwise
DATA_DIR = Path(str(files("vantage_data")))
DEFAULT_MAP = DATA_DIR / "osm" / "singapore_cbd_buildings.geojson"
# Raffles Place, Singapore: the green in the middle of the CBD towers, at street level
DEFAULT_POI_LAT_LON_ALT = (1.28410, 103.85150, 0.0)
