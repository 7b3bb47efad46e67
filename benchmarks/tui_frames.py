"""Terminal UI redraw with the bundled Singapore map and two simulated vehicles streaming
telemetry: how long a map frame takes to draw, and how long a key press takes to show.

Run: .venv/bin/python benchmarks/tui_frames.py [--presses 60] [--size 200x60]

Headless (``App.run_test``), so it measures Vantage's work - rasterizing the footprints
and building the strips - and Textual's compositing, not a terminal emulator's painting.
Input latency is from the key press until the canvas has drawn the new view.
"""

from __future__ import annotations

import argparse
import asyncio
import sys
import time
from pathlib import Path

import numpy as np
from textual import events

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.defaults import DATA_DIR
from gcs.sim.config import SimConfig
from gcs.sim.in_process import start_simulated
from gcs.tui.app import VantageApp
from gcs.tui.map_canvas import MapCanvas
from missions.procedures.procedure_file import load_procedure
from planning.city.load import load_city

KEYS = ["right", "up", "plus", "left", "down", "minus"]


async def measure(app, presses: int, size):
    latencies = []
    async with app.run_test(size=size) as pilot:
        await pilot.pause(0.5)
        canvas = app.query_one(MapCanvas)
        draws = []
        for i in range(presses):
            before = canvas.frames
            t = time.perf_counter()
            # the key goes in as the terminal driver would deliver it (pilot.press also
            # waits for the whole app to fall idle, which the telemetry timers never let it)
            app.post_message(events.Key(KEYS[i % len(KEYS)], None))
            while canvas.frames == before and time.perf_counter() - t < 2.0:
                await asyncio.sleep(0.001)
            latencies.append(time.perf_counter() - t)
            draws.append(canvas.frame_ms)
            await asyncio.sleep(0.05)
        await pilot.pause(2.0)  # let the vehicles' telemetry redraw the map on its own
        streamed = canvas.frames
    return np.array(draws), np.array(latencies) * 1000, streamed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--presses", type=int, default=60)
    ap.add_argument("--size", default="200x60")
    args = ap.parse_args()
    cols, rows = (int(v) for v in args.size.split("x"))
    spec = load_procedure(DATA_DIR / "procedures" / "parliament_house.toml")
    city = load_city(spec.map_path)
    home = spec.home_map_m(city)
    sessions = [
        start_simulated(
            city, SimConfig(home_map_m=(float(home[0]) + 10 * i, float(home[1]))), system_id=1 + i
        )
        for i in range(2)
    ]
    try:
        app = VantageApp(city, spec, sessions[0], more_sessions=sessions[1:])
        draws, lat, frames = asyncio.run(measure(app, args.presses, (cols, rows)))
    finally:
        for s in sessions:
            s.close()
    print(f"map: {len(city)} buildings, terminal {cols}x{rows}, 2 simulated vehicles streaming")
    print(f"{'':<22} {'p50':>8} {'p95':>8} {'max':>8}")
    for label, v in (("map frame draw (ms)", draws), ("key to new frame (ms)", lat)):
        print(f"{label:<22} {np.median(v):8.1f} {np.percentile(v, 95):8.1f} {v.max():8.1f}")
    print(f"frames drawn in all: {frames} ({args.presses} key presses, telemetry redraws at 2 Hz)")
    print("goal: a frame well under a 30-60 Hz terminal's 16-33 ms; key to frame under 100 ms")


if __name__ == "__main__":
    main()
