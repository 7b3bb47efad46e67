"""Vantage's pytest plugin: fixtures for scripted mission tests, installed with the package
(the ``pytest11`` entry point ``vantage``), so any project's tests get them.

- ``vantage_sim(...)``: a factory. Each call starts Vantage's simulator on a UDP port of
  its own, a lossy hop in front of it (``gcs.mock_links.UdpRelay``, seeded) and a
  connected ``gcs.vehicle.Vehicle`` through the hop, returned once its heartbeat and
  first position have come (``SimSession``). ``session.url`` is the simulator's own port:
  the CLI, MAVProxy or QGroundControl can join it, past the faults, while the test runs.
- ``vantage_sitl(airframe)``: the same shape on ArduPilot SITL (``gcs.sitl``), skipped
  with the reason where no SITL binary is found (``$VANTAGE_SITL_DIR``, ``../shared/sitl``).
- ``wait_until``: ``gcs.waiting.wait_until``, which fails naming what it waited for.

Calls block and run on the test's thread; the vehicle's state is refreshed by the GCS's
own telemetry thread. Teardown stops everything each factory started (vehicle, link,
relay, simulator or SITL), also when the test fails mid-flight.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, field

import pytest

from gcs.waiting import wait_until as _wait_until

READY_S = 15.0


@dataclass
class SimSession:
    """What ``vantage_sim`` returns: the GCS's ``vehicle``, the simulator (``sim``: the
    truth, e.g. ``sim.missions.missions[0]``, ``sim.true_position_m``), the ``url`` other
    programs join it on, and the hop's ``faults`` (``set_faults`` changes them)."""

    vehicle: object
    sim: object
    url: str
    relay: object
    _closers: list = field(default_factory=list, repr=False)

    @property
    def faults(self):
        return self.relay.faults

    def set_faults(self, faults) -> None:
        """New faults on the GCS's hop from now on (``FaultModel(drop=1.0)``: the link goes dark)."""
        self.relay.set_faults(faults)

    def close(self) -> None:
        for close in reversed(self._closers):
            with contextlib.suppress(Exception):
                close()
        self._closers.clear()


def _ready(vehicle) -> bool:
    st = vehicle.state
    located = math.isfinite(st.lat_deg) or all(map(math.isfinite, st.local_ned_m))
    return st.autopilot is not None and located


def start_sim(
    airframe: str = "copter",
    autopilot: str = "ardupilot",
    loss: float = 0.0,
    seed: int = 0,
    speedup: float = 10.0,
    gps_denied: bool = False,
    city=None,
    faults=None,
    system_id: int = 1,
    **config,
) -> SimSession:
    """A simulated vehicle behind a seeded lossy hop, and a ``Vehicle`` connected through it.
    ``faults`` (a ``FaultModel``) replaces ``loss``; ``config``: more ``SimConfig`` fields."""
    from gcs.mock_links import FaultModel, UdpRelay, free_udp_port
    from gcs.sim.config import SimConfig
    from gcs.sim.vehicle import SimVehicle
    from gcs.urls import UrlRole, open_connection
    from gcs.vehicle import Vehicle
    from missions.airframe import Airframe
    from missions.autopilot import Autopilot

    cfg = SimConfig(
        vehicle=Airframe(airframe), autopilot=Autopilot(autopilot), speedup=speedup, gps_denied=gps_denied,
        seed=seed, **config,
    )  # fmt: skip
    port = free_udp_port()
    here = f"udpin:127.0.0.1:{port}"
    conn = open_connection(here, system_id=system_id, component_id=1, role=UrlRole.VEHICLE)
    session = SimSession(None, None, f"udpout:127.0.0.1:{port}", None)
    session._closers.append(conn.close)
    try:
        sim = SimVehicle(conn, city, cfg).start()
        session.sim = sim
        session._closers.append(sim.stop)
        relay = UdpRelay(("127.0.0.1", port), faults or FaultModel(drop=loss, seed=seed))
        session.relay = relay
        session._closers.append(relay.stop)
        vehicle = Vehicle.connect(f"udpout:127.0.0.1:{relay.front_port}", wait_s=READY_S, system_id=system_id)
        session.vehicle = vehicle
        session._closers.append(vehicle.close)
        _wait_until(lambda: _ready(vehicle), READY_S, "the simulator's first mode and position", vehicle)
    except BaseException:
        session.close()
        raise
    return session


@dataclass
class SitlSession:
    """What ``vantage_sitl`` returns: the ``vehicle`` on SITL's SERIAL0, ``sitl`` itself
    (``gcs.sitl.Sitl``), and ``url``, SITL's SERIAL1, for another program to join."""

    vehicle: object
    sitl: object
    url: str

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.vehicle.close()
        self.sitl.stop()


def start_sitl(airframe: str = "copter", speedup: float = 5.0) -> SitlSession:
    """ArduPilot SITL (``gcs.sitl``) with a ``Vehicle`` connected and streaming; heartbeats
    at 1 Hz of SITL's own time, so its GCS failsafe never counts this test gone."""
    from gcs.sitl import Sitl, missing_reason
    from gcs.vehicle import Vehicle

    reason = missing_reason(airframe)
    if reason is not None:
        pytest.skip(reason)
    sitl = Sitl.start(airframe, speedup=speedup)
    try:
        sitl.wait_ready(120)
        vehicle = Vehicle.connect(sitl.url, wait_s=READY_S, heartbeat_hz=speedup)
        _wait_until(lambda: _ready(vehicle), READY_S, "SITL's first mode and position", vehicle)
    except BaseException:
        sitl.stop()
        raise
    return SitlSession(vehicle, sitl, sitl.serial1_url)


def _sessions_of(start):
    """A fixture's body: yields the factory, then stops every session it started."""
    sessions: list = []

    def make(*args, **kwargs):
        session = start(*args, **kwargs)
        sessions.append(session)
        return session

    yield make
    for s in reversed(sessions):
        s.close()


@pytest.fixture
def vantage_sim():
    """``vantage_sim(airframe="copter"|"plane", autopilot="ardupilot"|"px4", loss=0.0,
    seed=0, speedup=10.0, gps_denied=False, city=None, faults=None, **SimConfig fields)``:
    a started ``SimSession``; every one is stopped after the test."""
    yield from _sessions_of(start_sim)


@pytest.fixture
def vantage_sitl():
    """``vantage_sitl(airframe="copter"|"plane", speedup=5.0)``: a started ``SitlSession``
    (skipped, with the reason, without SITL); every one is stopped after the test."""
    yield from _sessions_of(start_sitl)


@pytest.fixture
def wait_until():
    """``wait_until(predicate, timeout_s, what, state=None)`` (``gcs.waiting``)."""
    return _wait_until
