"""Shared fixtures and the hypothesis profiles.

``dev`` (the default) and ``ci`` (CI=true, more examples) are derandomized, so the
README's test command gives the same verdict on every run; ``explore``
(HYPOTHESIS_PROFILE=explore) draws fresh examples to hunt for new failures."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "dev", max_examples=30, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "explore", max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "ci", max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile("ci" if os.environ.get("CI") else os.environ.get("HYPOTHESIS_PROFILE", "dev"))

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "data"


@pytest.fixture(scope="session")
def singapore():
    from planning.city import load_city

    return load_city(DATA / "osm" / "singapore_cbd_buildings.geojson")
