"""Waiting on a vehicle in a scripted test: ``wait_until(predicate, timeout_s, what)``.

Calls block; the vehicle's state comes from the GCS's own telemetry thread, so a test
polls it (a tenth of a second is far below any telemetry rate that matters). A timeout
fails the test with an ``AssertionError`` naming what was awaited and, where ``state``
is given (a callable, or anything with a ``.state``, such as a ``Vehicle``), the last
state seen: mode, armed, landed state, position, link.
"""

from __future__ import annotations

import time
from collections.abc import Callable


def describe_state(st) -> str:
    """One line of a ``VehicleState``: what a timed-out wait says it last saw."""
    n, e, d = st.local_ned_m
    return (
        f"mode {st.mode_label}, {'armed' if st.armed else 'disarmed'}, {st.landed_state.lower()},"
        f" local N {n:.1f} E {e:.1f} D {d:.1f} m, lat/lon {st.lat_deg:.6f}, {st.lon_deg:.6f},"
        f" heartbeat {st.link.heartbeat_age_s:.1f} s ago, last text {st.status_texts[-1:] or '-'}"
    )


def wait_until(
    predicate: Callable[[], object], timeout_s: float, what: str, state=None, poll_s: float = 0.05
):
    """``predicate()``'s first truthy value within ``timeout_s``; else an ``AssertionError``
    naming ``what`` (and the last state, with ``state``)."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() >= deadline:
            break
        time.sleep(poll_s)
    message = f"timed out after {timeout_s:g} s waiting for {what}"
    if state is not None:
        st = state() if callable(state) else state.state
        message += "; last state: " + (describe_state(st) if hasattr(st, "local_ned_m") else repr(st))
    raise AssertionError(message)
