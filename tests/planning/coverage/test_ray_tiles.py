"""The tiled plan on a real local Ray runtime of 2 workers (started once for this module,
stopped at its end): the same plan on 1 or 2 workers, per-tile progress, coverage beside
the single-process plan, and a tile that fails named instead of silently missing."""

from __future__ import annotations

import json
import shutil
import tempfile

import numpy as np
import pytest

from planning.coverage.params import CameraParams, CoverageParams
from planning.coverage.planner import plan_coverage
from planning.coverage.scenario import load_scenario
from planning.coverage.stage import Stage
from planning.errors import ExitCode, TaskFailedError
from tests.conftest import DATA

ray = pytest.importorskip("ray", reason="Ray is vantage[cluster]'s; the README's test command installs it")
pytestmark = pytest.mark.xdist_group("ray")  # one runtime for the module, on one pytest worker

TILE_M = 8.0  # the 20 m city in 9 tiles


@pytest.fixture(scope="module")
def runtime():
    """Its own runtime and its own short temp dir (Ray's socket paths must stay under 108
    characters), both gone at the end."""
    temp = tempfile.mkdtemp(prefix="ray-", dir="/tmp")
    ray.init(
        address="local",
        num_cpus=2,
        include_dashboard=False,
        configure_logging=False,
        log_to_driver=False,
        _temp_dir=temp,
    )
    try:
        yield
    finally:
        ray.shutdown()
        shutil.rmtree(temp, ignore_errors=True)


@pytest.fixture(scope="module")
def city20():
    return load_scenario(DATA / "scenarios" / "thesis_20m.toml")


def _tiled(sc, workers, progress=None, vantage=None, uavs=1):
    from planning.coverage.ray_tiles import RayTiles

    kwargs = {"vantage": vantage} if vantage else {}
    with RayTiles(workers, tile_m=TILE_M, **kwargs) as engine:
        return plan_coverage(sc.city, sc.area, sc.interval_m, uavs, CoverageParams(), progress, engine)


def _vantage(sc, workers, progress=None, params=None, **engine):
    """The merged vantage set alone: the plan after it has OR-Tools' time-limited search,
    which need not give the same tours twice."""
    from planning.coverage.planner import cruise_altitude
    from planning.coverage.ray_tiles import RayTiles
    from planning.coverage.stage import StageRun
    from planning.coverage.surface import sample_surface

    params = params or CoverageParams()
    surface = sample_surface(sc.city, sc.area, sc.interval_m)
    cruise = cruise_altitude(sc.city, sc.area, params)
    with RayTiles(workers, **{"tile_m": TILE_M, **engine}) as tiles:
        return tiles.vantage_set(sc.city, sc.area, surface, cruise, params, None, StageRun(progress))


def test_the_tiles_vantage_set_is_the_same_on_one_worker_and_on_two(runtime, city20):
    calls = []
    two = _vantage(city20, 2, lambda s, d, n: calls.append((s, d, n)))
    one = _vantage(city20, 1)
    assert len(two.tiles) == 9 and "9 tiles on 2 workers" in two.describe()
    assert one.workers == 1 and two.workers == 2
    assert [v.target for v in one.found.views] == [v.target for v in two.found.views]
    assert np.array_equal([v.position_m for v in one.found.views], [v.position_m for v in two.found.views])
    assert (one.reach == two.reach).all() and one.dropped == two.dropped
    # per tile: each tiled stage counts its 9 tiles as they end
    for stage in (Stage.VISIBILITY, Stage.VIEWS):
        assert [d for s, d, n in calls if s is stage] == list(range(10))
        assert {n for s, d, n in calls if s is stage} == {9}


def test_skies_cast_and_freed_in_bands_give_the_same_vantage_set(runtime, city20):
    calls = []
    # cameras within 10 deg of the zenith: a window reaches 3.4 m past its 4 m tile, so a
    # tile's views need its neighbours' skies only, not the whole city's (25 tiles)
    params = CoverageParams(camera=CameraParams(alpha_max_deg=10.0))
    whole = _vantage(city20, 2, params=params, tile_m=4.0)
    budget = whole.skies_held_bytes // 3
    say = lambda s, d, n: calls.append((s, d, n))  # noqa: E731
    banded = _vantage(city20, 2, say, params, tile_m=4.0, sky_budget_bytes=budget)
    assert whole.sky_bands == 1 and banded.sky_bands >= 3
    assert 0 < banded.skies_held_bytes < whole.skies_held_bytes
    assert f"({banded.sky_bands} bands)" in banded.describe()
    assert [v.target for v in whole.found.views] == [v.target for v in banded.found.views]
    assert np.array_equal([v.axis for v in whole.found.views], [v.axis for v in banded.found.views])
    assert (whole.reach == banded.reach).all()
    # progress still counts each stage's tiles once, across the bands
    for stage in (Stage.VISIBILITY, Stage.VIEWS):
        assert [d for s, d, n in calls if s is stage] == list(range(len(whole.tiles) + 1))


def test_every_stage_of_a_tiled_plan_is_announced_and_timed(runtime, city20):
    calls = []
    plan = _tiled(city20, 2, lambda s, d, n: calls.append(s))
    assert set(calls) == {
        Stage.SAMPLING,
        Stage.VISIBILITY,
        Stage.VIEWS,
        Stage.MERGE,
        Stage.SEQUENCING,
        Stage.PATHS,
        Stage.VERIFICATION,
    }
    assert set(calls) | {"total"} == set(plan.timing_s)


def test_the_tiled_plan_covers_what_the_single_process_plan_covers(runtime, city20):
    single = plan_coverage(city20.city, city20.area, city20.interval_m, 2)
    tiled = _tiled(city20, 2, uavs=2)
    assert tiled.feasible
    assert (tiled.reachable == single.reachable).all()
    assert tiled.coverage_fraction >= single.coverage_fraction - 0.005
    # every tile reports what it cost and what it sent through the object store
    for t in tiled.tiles:
        assert t.own_points > 0 and t.window_points >= t.own_points
        assert t.task_s["visibility"] > 0 and t.task_s["stage1_views"] > 0
        assert t.bytes_in > 0 and t.bytes_out > 0
    assert sum(t.own_points for t in tiled.tiles) == len(tiled.surface)
    assert json.loads(json.dumps(tiled.as_dict()))["tiles"][0]["name"].startswith("tile 0 (row 0, col 0")


def test_a_tile_that_raises_ends_the_plan_with_its_name(runtime, city20):
    from planning.coverage.tiles import tile_vantage

    def fails_on_tile_4(job, window, *skies):
        if job.tile.index == 4:
            raise ValueError("a fault injected in tile 4")
        return tile_vantage(job, window, *skies)

    with pytest.raises(TaskFailedError) as caught:
        _tiled(city20, 2, vantage=fails_on_tile_4)
    message = str(caught.value)
    assert message.startswith("tile 4 (row 1, col 1; x ")
    assert "stage I (PSO)" in message and "ValueError: a fault injected in tile 4" in message
    assert caught.value.exit_code == ExitCode.NOT_FEASIBLE
    assert "\n" not in message


def test_the_command_line_plans_in_tiles_and_reports_them(runtime, capsys):
    from gcs.cli import main

    code = main(
        [
            "plan",
            "coverage",
            "--scenario",
            str(DATA / "scenarios" / "thesis_20m.toml"),
            "--workers",
            "2",
            "--tile-m",
            str(TILE_M),
            "--json",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    # the exit code follows the loops' limits, and the loops follow OR-Tools' time-limited
    # tour, which a loaded machine can change: the code must agree with the plan it printed
    assert code == (ExitCode.OK if out["feasible"] else ExitCode.NOT_FEASIBLE), out["notes"]
    assert len(out["tiles"]) == 9 and "9 tiles on 2 workers" in out["notes"]["tiles"]
    assert out["timing_s"]["merge"] >= 0 and out["coverage_fraction"] > 0.95


def test_the_tui_plans_in_tiles_and_shows_each_tile_as_it_ends(runtime, singapore, tmp_path):
    import asyncio

    from gcs.tui.app import VantageApp
    from gcs.tui.map_canvas import MapCanvas
    from gcs.tui.plan_pane import PlanPane
    from tests.gcs.tui.test_tui import SIZE, SPEC, until

    async def go():
        app = VantageApp(singapore, SPEC, out_dir=tmp_path)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause(0.1)
            canvas = app.query_one(MapCanvas)
            centre = singapore.frame.to_local(1.2841, 103.8515)[:2]
            canvas.centre_on(centre, m_per_dot=250.0 / (canvas.size.width * 2))  # 250 m: tiles of 100 m
            app.query_one("#workers").value = "2"
            app.query_one("#interval_m").value = "8"
            await pilot.press("C")
            seen = set()
            for _ in range(2400):  # the status as the operator sees it, every 50 ms
                seen.add(str(app.query_one("#plan-status").render()))
                if app.query_one(PlanPane).coverage_plan is not None:
                    break
                await pilot.pause(0.05)
            plan = app.query_one(PlanPane).coverage_plan
            assert plan is not None, f"no plan; the status went {sorted(seen)}"
            assert plan.tiles and len(plan.uavs) == 2
            tiles = len(plan.tiles)
            assert any(f"/{tiles} tiles)" in s and "visibility" in s for s in seen), sorted(seen)
            await until(
                pilot, lambda: any("tiles on 2 workers" in e for e in app.events), 5, "the tiles' log line"
            )

    asyncio.run(go())


# last in the module: the raylet reports the killed worker on the driver's stdout a moment
# later, which would land in the next test's captured output (a --json test reads it)
def test_a_worker_that_dies_ends_the_plan_with_the_tile_it_held(runtime, city20):
    from planning.coverage.tiles import tile_vantage

    def dies_on_tile_2(job, window, *skies):
        if job.tile.index == 2:
            import os

            os._exit(3)
        return tile_vantage(job, window, *skies)

    with pytest.raises(TaskFailedError, match=r"^tile 2 \(row 0, col 2; .*stage I \(PSO\)"):
        _tiled(city20, 2, vantage=dies_on_tile_2)
