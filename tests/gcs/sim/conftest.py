"""Helpers for the simulator tests: waiting on telemetry (``gcs.waiting``, the plugin's), and a
home on open ground."""

from __future__ import annotations

import pytest

from gcs.waiting import wait_until


@pytest.fixture()
def waiter():
    return wait_until
