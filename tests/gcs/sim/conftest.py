"""Helpers for the simulator tests: waiting on telemetry, and a home on open ground."""

from __future__ import annotations

import time

import pytest


def wait_until(predicate, timeout_s: float, what: str, poll_s: float = 0.05):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(poll_s)
    raise AssertionError(f"timed out after {timeout_s:g} s waiting for {what}")


@pytest.fixture()
def waiter():
    return wait_until
