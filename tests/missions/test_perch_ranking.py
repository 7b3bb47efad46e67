"""Perches whose scan the map predicts not to localize are tried last, in plan order."""

from __future__ import annotations

import numpy as np

import missions.procedures.perch_and_stare as procedure_module
from missions.procedures.perch_and_stare import PerchAndStare
from missions.procedures.procedure_file import load_procedure
from perception.match_result import MatchResult, rejected
from planning.perch.planner import plan_perch
from tests.conftest import DATA

SPEC = load_procedure(DATA / "procedures" / "parliament_house.toml")


def test_a_perch_predicted_not_to_localize_goes_last(singapore, monkeypatch, tmp_path):
    plan = plan_perch(singapore, SPEC.target(singapore), SPEC.perch)
    perches = plan.perches[:3]
    assert len(perches) == 3
    asked = []

    def predict(city, hover, band, radius_m, params):
        asked.append((hover, band))
        if np.allclose(hover[:2], perches[0].position_m[:2]):
            return rejected("the outline does not pin the pose")
        return MatchResult(0.0, 0.0, 0.0, 1.0, 1.0, True, 1.0, 1.0, reason="accepted")

    monkeypatch.setattr(procedure_module, "predict_localization", predict)
    proc = PerchAndStare(None, singapore, SPEC.target(singapore), SPEC.home_map_m(singapore), tmp_path, bool)
    log = []
    proc.journal.on_transition = log.append
    assert proc._ranked_by_localization(perches) == [perches[1], perches[2], perches[0]]
    assert any("perch 1 is predicted not to localize" in t.reason for t in log)
    # each prediction hovers where the procedure will scan from, above the perch's roof
    roof_z = singapore.top_m[perches[0].building_index]
    assert asked[0][0][2] == roof_z + SPEC.procedure.scan_height_m
    assert asked[0][1][0] <= roof_z <= asked[0][1][1]
