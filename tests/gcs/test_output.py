"""JSON output: strict JSON, and a value that was not measured is null, not a crash."""

from __future__ import annotations

import json
import math

import numpy as np

from gcs.cmd.output import dumps
from perception.landing import ZoneVerdict


def test_unmeasured_values_are_null_and_the_rest_survive():
    # a zone with too few scan points has no inclination or roughness
    zone = ZoneVerdict(0, np.zeros((4, 2)), 29, math.nan, math.nan, 0, False, "only 29 scan points")
    data = {"zone": zone.as_dict(), "sigma": np.float32("inf"), "xyz": np.array([1.5, np.nan]), "n": 3}
    out = json.loads(dumps(data))
    assert out["zone"]["inclination_deg"] is None and out["zone"]["roughness_mm"] is None
    assert out["zone"]["points"] == 29 and out["zone"]["reason"] == "only 29 scan points"
    assert out["sigma"] is None and out["xyz"] == [1.5, None] and out["n"] == 3
