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


@pytest.fixture(autouse=True)
def _telemetry_logs_in_the_tests_own_folder(tmp_path_factory, monkeypatch):
    """Commands record a .tlog by default (gcs.tlog); in tests, not in the user's home."""
    monkeypatch.setenv("VANTAGE_LOG_DIR", str(tmp_path_factory.getbasetemp() / "tlogs"))


@pytest.fixture(scope="session")
def singapore():
    from planning.city import load_city

    return load_city(DATA / "osm" / "singapore_cbd_buildings.geojson")


# --- real ArduPilot SITL (gcs.sitl): skipped with the reason where no binary is found -----


def require_sitl(vehicle: str) -> None:
    """Skip the test, with the reason, where no SITL binary for ``vehicle`` is found."""
    from gcs.sitl import missing_reason

    reason = missing_reason(vehicle)
    if reason is not None:
        pytest.skip(reason)


def _start_sitl(vehicle: str, **kwargs):
    from gcs.sitl import Sitl

    require_sitl(vehicle)
    sitl = Sitl.start(vehicle, **kwargs)
    try:
        sitl.wait_ready()
        yield sitl
    finally:
        sitl.stop()


@pytest.fixture(scope="module")
def sitl_copter():
    """ArduCopter SITL (speedup 5) for a whole test module; SERIAL0 over UDP (``sitl.url``)."""
    yield from _start_sitl("copter", speedup=5)


@pytest.fixture(scope="module")
def sitl_plane():
    """ArduPlane SITL (speedup 5) for a whole test module; SERIAL0 over UDP (``sitl.url``)."""
    yield from _start_sitl("plane", speedup=5)


@pytest.fixture()
def fresh_sitl_copter():
    """ArduCopter SITL of this test alone (for tests that change its parameters or fly it)."""
    yield from _start_sitl("copter", speedup=5)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """A test that failed while its SITL had died is reported as SITL's death, with its log."""
    outcome = yield
    report = outcome.get_result()
    if not report.failed:
        return
    from gcs.sitl import Sitl

    for value in getattr(item, "funcargs", {}).values():
        if isinstance(value, Sitl) and not value.alive():
            report.longrepr = (
                f"SITL {value.vehicle} died during the test (exit code {value.process.returncode}); "
                f"this is the autopilot's failure, not Vantage's. Its log ends:\n{value.log_tail()}"
            )
            report.sections.append(("SITL", "died"))


def pytest_collection_modifyitems(items) -> None:
    """The tests that fly real SITL run on one pytest worker, one after another: two rigs
    at once (each SITL at 5x with its payload and a GCS) starved the busy-TUI test's
    heartbeat thread of the 2-core machine for 0.88 s in a CI run, against its 0.8 s bound."""
    for item in items:
        if "sitl" in item.path.parts or item.get_closest_marker("sitl_rig"):
            item.add_marker(pytest.mark.xdist_group("sitl"))
