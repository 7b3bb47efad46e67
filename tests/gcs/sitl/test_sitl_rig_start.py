"""The LiDAR rig's SITL start: a SITL whose SERIAL1 does not open is stopped and another
one started, instead of the rig failing (a loaded suite once waited 30 s for it)."""

from __future__ import annotations

import pytest

from gcs.sitl import Sitl, SitlError
from tests.conftest import require_sitl


@pytest.fixture()
def parm(tmp_path):
    require_sitl("copter")
    p = tmp_path / "rig.parm"
    p.write_text("SIM_SPEEDUP 5\n")
    return p


def test_a_sitl_whose_serial1_stays_shut_is_replaced(parm, monkeypatch):
    from gcs.payload.rig import _sitl_with_serial1

    started, real = [], Sitl.wait_serial1

    def shut_the_first_time(self, timeout_s: float = 30.0):
        started.append(self)
        if len(started) == 1:
            raise SitlError("SERIAL1 was not open")
        return real(self, timeout_s)

    monkeypatch.setattr(Sitl, "wait_serial1", shut_the_first_time)
    sitl = _sitl_with_serial1(5.0, (1.2865, 103.8543, 10.0, 0.0), parm)
    try:
        assert len(started) == 2 and started[1] is sitl
        assert started[0].process.poll() is not None, "the first SITL was left running"
        assert sitl.process.poll() is None
    finally:
        sitl.stop()


def test_three_shut_serial1s_end_the_start_with_the_error(parm, monkeypatch):
    from gcs.payload.rig import _sitl_with_serial1

    seen = []

    def never(self, timeout_s: float = 30.0):
        seen.append(self)
        raise SitlError("SERIAL1 was not open")

    monkeypatch.setattr(Sitl, "wait_serial1", never)
    with pytest.raises(SitlError, match="SERIAL1 was not open"):
        _sitl_with_serial1(5.0, (1.2865, 103.8543, 10.0, 0.0), parm)
    assert len(seen) == 3 and all(s.process.poll() is not None for s in seen)
