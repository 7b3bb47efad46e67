"""JSON output: strict JSON, and a value that was not measured is null, not a crash."""

from __future__ import annotations

import json
import math

import numpy as np

from gcs.json_text import dumps
from perception.landing import ZoneVerdict


def test_unmeasured_values_are_null_and_the_rest_survive():
    # a zone with too few scan points has no inclination or roughness
    zone = ZoneVerdict(0, np.zeros((4, 2)), 29, math.nan, math.nan, 0, False, "only 29 scan points")
    data = {"zone": zone.as_dict(), "sigma": np.float32("inf"), "xyz": np.array([1.5, np.nan]), "n": 3}
    out = json.loads(dumps(data))
    assert out["zone"]["inclination_deg"] is None and out["zone"]["roughness_mm"] is None
    assert out["zone"]["points"] == 29 and out["zone"]["reason"] == "only 29 scan points"
    assert out["sigma"] is None and out["xyz"] == [1.5, None] and out["n"] == 3


def test_inside_stdout_to_stderr_nothing_reaches_stdout_from_python_or_from_c(capfd):
    import os
    import sys

    from gcs.cmd.output import print_json, stdout_to_stderr

    with stdout_to_stderr():
        print("a library's report")
        sys.stdout.write("more of it\n")
        os.write(1, b"from C, on descriptor 1\n")
    print_json({"plan": 1})
    out, err = capfd.readouterr()
    assert json.loads(out) == {"plan": 1}
    assert "a library's report" in err and "more of it" in err and "from C, on descriptor 1" in err


def test_stdout_comes_back_after_an_exception(capfd):
    import pytest

    from gcs.cmd.output import stdout_to_stderr

    with pytest.raises(ValueError), stdout_to_stderr():
        raise ValueError("no plan")
    print("the error line's neighbour")
    assert capfd.readouterr().out == "the error line's neighbour\n"
