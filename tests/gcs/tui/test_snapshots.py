"""Snapshot tests of the map and landing screens (pytest-textual-snapshot: the app's SVG
screenshot against the stored one; ``--snapshot-update`` rewrites them after a reviewed
change)."""

from __future__ import annotations

import numpy as np

from gcs.sim.lidar import Drift, LidarParams, simulate_scan
from gcs.tui.app import VantageApp
from gcs.tui.cloud_view import CloudView
from gcs.tui.plan_pane import PlanPane
from missions.procedures.landing_zone import zone_for_perch
from missions.procedures.procedure_file import load_procedure
from perception.pipeline import check_landing
from planning.perch.planner import plan_perch
from tests.conftest import DATA

SPEC = load_procedure(DATA / "procedures" / "parliament_house.toml")
SIZE = (140, 42)


def test_map_screen_with_perches(snap_compare, singapore, tmp_path):
    app = VantageApp(singapore, SPEC, out_dir=tmp_path)

    async def run_before(pilot):
        await pilot.pause(0.1)
        plan = plan_perch(singapore, SPEC.target(singapore), SPEC.perch)
        app.query_one(PlanPane).post_message(PlanPane.PerchesPlanned(plan))
        target = np.asarray(app.scene.target_m)
        app.query_one("MapCanvas").centre_on(target[:2], m_per_dot=0.6)
        await pilot.pause(0.1)

    assert snap_compare(app, run_before=run_before, terminal_size=SIZE)


def test_landing_screen_with_a_checked_scan(snap_compare, singapore, tmp_path):
    plan = plan_perch(singapore, SPEC.target(singapore), SPEC.perch)
    perch = plan.perches[0]
    roof = float(singapore.top_m[perch.building_index])
    zone = zone_for_perch(singapore, perch.building_index, perch.position_m[:2], 1.5)
    hover = np.array([perch.position_m[0], perch.position_m[1], roof + 15])
    drift = Drift(hover[0] - 40, hover[1] + 25, 4.0)
    scan = simulate_scan(singapore, hover, drift, LidarParams(range_noise_m=0.005), seed=3, heading_deg=20.0)
    from dataclasses import replace

    params = SPEC.check  # the procedure's, as the TUI runs it
    params = replace(params, filters=replace(params.filters, altitude_min_m=3.0, altitude_max_m=hover[2] - 1))
    report = check_landing(scan.xyz_vehicle, singapore, [zone], hover[:2], scan.geometry, params)
    app = VantageApp(singapore, SPEC, out_dir=tmp_path)

    async def run_before(pilot):
        await pilot.pause(0.1)
        await pilot.press("l")
        app.query_one(CloudView).show(scan.xyz_vehicle, report, singapore)
        app.query_one("#verdict").update(f"{'LAND' if report.land else 'DO NOT LAND'}: {report.reason}")
        await pilot.pause(0.1)

    assert snap_compare(app, run_before=run_before, terminal_size=SIZE)
