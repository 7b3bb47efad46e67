"""The bundled defaults that let every command run on a fresh machine with no arguments."""

from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
DATA_DIR = REPO_ROOT / "data"
DEFAULT_MAP = DATA_DIR / "osm" / "singapore_cbd_buildings.geojson"
# Raffles Place, Singapore: the green in the middle of the CBD towers, at street level
DEFAULT_POI_LAT_LON_ALT = (1.28410, 103.85150, 0.0)
