"""Export the README's screenshots of the terminal UI (SVG, as Textual saves them).

Run: .venv/bin/python scripts/tui_screenshots.py [--out data/screenshots]

It starts a GPS-denied simulated copter in-process, opens the UI on it headless, and
saves the map with the perch plan, the plan tab with a coverage plan, the vehicle tab,
the approval modal over the landing tab (the scan, its contours and the matched map
outline), and the log after the perch.
"""

from __future__ import annotations

import argparse
import asyncio
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.defaults import DATA_DIR
from gcs.sim.config import SimConfig
from gcs.sim.in_process import start_simulated
from gcs.tui.app import VantageApp
from gcs.tui.landing_pane import LandingPane
from gcs.tui.map_canvas import MapCanvas
from gcs.tui.modals import ApprovalScreen
from missions.procedures.procedure_file import load_procedure
from planning.city.load import load_city


async def wait_for(pilot, predicate, timeout_s: float) -> None:
    for _ in range(int(timeout_s / 0.05)):
        if predicate():
            return
        await pilot.pause(0.05)
    raise TimeoutError("the UI did not get there in time")


async def shoot(app, out: Path) -> list[Path]:
    saved = []

    def save(name: str) -> None:
        saved.append(Path(app.save_screenshot(filename=f"{name}.svg", path=str(out))))

    async with app.run_test(size=(160, 48)) as pilot:
        await pilot.pause(0.2)
        await pilot.press("P")
        await wait_for(pilot, lambda: len(app.scene.perches_m) > 0, 30)
        app.query_one(MapCanvas).centre_on(np.asarray(app.scene.target_m)[:2], m_per_dot=0.5)
        await pilot.pause(0.3)
        save("map")
        canvas = app.query_one(MapCanvas)
        centre = app.city.frame.to_local(1.2841, 103.8515)[:2]
        canvas.centre_on(centre, m_per_dot=120.0 / (canvas.size.width * 2))
        await pilot.press("C")
        await wait_for(pilot, lambda: len(app.scene.paths_m) > 0, 120)
        await pilot.press("p")
        await pilot.pause(0.2)
        save("plan")
        await pilot.press("m")
        await pilot.pause(0.3)
        save("coverage_map")
        await pilot.press("r")
        await wait_for(pilot, lambda: isinstance(app.screen, ApprovalScreen), 120)
        await pilot.pause(0.3)
        save("approval")
        await pilot.press("a")
        await wait_for(pilot, lambda: app.query_one(LandingPane).result is not None, 120)
        await pilot.press("l")
        await pilot.pause(0.3)
        save("landing")
        await pilot.press("v")
        await pilot.pause(0.6)
        save("vehicle")
        await pilot.press("g")
        await pilot.pause(0.3)
        save("log")
    return saved


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=str(DATA_DIR / "screenshots"))
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    spec = load_procedure(DATA_DIR / "procedures" / "parliament_house.toml")
    city = load_city(spec.map_path)
    home = spec.home_map_m(city)
    config = SimConfig(speedup=20.0, gps_denied=True, home_map_m=(float(home[0]), float(home[1])))
    with start_simulated(city, config) as session:
        for path in asyncio.run(shoot(VantageApp(city, spec, session, out_dir=out / "run"), out)):
            print(path)


if __name__ == "__main__":
    main()
