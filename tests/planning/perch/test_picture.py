"""The perch plan's picture draws the camera's range the plan was made with."""

from __future__ import annotations

from dataclasses import replace

import pytest

from missions.procedures.procedure_file import load_procedure
from planning.perch.planner import plan_perch
from tests.conftest import DATA


@pytest.mark.parametrize("camera_range_m", [60.0, 80.0])
def test_the_range_circle_is_the_camera_range(singapore, tmp_path, monkeypatch, camera_range_m):
    import planning.perch.picture as picture

    spec = load_procedure(DATA / "procedures" / "parliament_house.toml")
    target = spec.target(singapore)
    params = replace(spec.perch, camera_range_m=camera_range_m)
    plan = plan_perch(singapore, target, params)
    radii = []
    circle = picture.plt.Circle

    def spy(xy, radius, **kw):
        radii.append(radius)
        return circle(xy, radius, **kw)

    monkeypatch.setattr(picture.plt, "Circle", spy)
    out = picture.draw_perch_plan(singapore, target, plan, tmp_path / "p.png", camera_range_m=camera_range_m)
    assert radii == [camera_range_m] and out.stat().st_size > 10_000
