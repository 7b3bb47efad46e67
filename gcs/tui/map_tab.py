"""The Map tab: the canvas (buildings by height and every overlay), the cursor's readout,
the layers' key list and a summary panel per vehicle. The target and hazards are set at
the cursor here; vehicles are drawn where the best frame estimate puts them."""

from __future__ import annotations

import numpy as np
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.widgets import Static

from gcs.tui.map_canvas import MapCanvas
from gcs.tui.map_layers import LAYERS, MapScene, VehicleMark
from gcs.tui.note import Note
from gcs.tui.vehicle_panel import VehiclePanel

HAZARD_RADIUS_M = 30.0  # a hazard set at the cursor
TRAIL_POINTS = 200


class MapTab(Horizontal):
    def __init__(self, city, scene: MapScene, sessions: list, **kwargs) -> None:
        super().__init__(**kwargs)
        self.city, self.scene, self.sessions = city, scene, sessions
        self._trails: dict[int, list[tuple[float, float]]] = {}
        self.following: int | None = None  # the vehicle kept centred (f)

    def compose(self) -> ComposeResult:
        yield MapCanvas(self.scene, id="canvas")
        with Vertical(id="side"):
            yield Static("", id="cursor")
            yield Static(self._layers_text({n for n, _, _ in LAYERS}), id="layers")
            for i, sess in enumerate(self.sessions):
                yield VehiclePanel(sess.vehicle, id=f"vehicle-summary-{i}", classes="vehicle-summary")

    @property
    def canvas(self) -> MapCanvas:
        return self.query_one(MapCanvas)

    @staticmethod
    def _layers_text(shown) -> str:
        return "\n".join(f"{key} [{'x' if name in shown else ' '}] {label}" for name, key, label in LAYERS)

    def toggle(self, layer: str) -> None:
        self.canvas.toggle(layer)
        self.query_one("#layers", Static).update(self._layers_text(self.canvas.shown))

    def on_map_canvas_cursor_moved(self, message: MapCanvas.CursorMoved) -> None:
        lat, lon, _ = self.city.frame.to_geodetic(np.array([message.x_m, message.y_m, 0.0]))
        self.query_one("#cursor", Static).update(
            f"cursor {message.x_m:.1f}, {message.y_m:.1f} m\n{lat:.6f}, {lon:.6f}"
        )

    def mark_target(self) -> None:
        x, y = self.canvas.cursor_m
        self.scene.target_m = (float(x), float(y), 0.0)
        self.canvas.redraw()
        self.post_message(Note(f"target set at {x:.1f}, {y:.1f} m"))

    def mark_hazard(self) -> None:
        x, y = self.canvas.cursor_m
        self.scene.hazards_m.append((float(x), float(y), HAZARD_RADIUS_M))
        self.canvas.redraw()
        self.post_message(Note(f"hazard at {x:.1f}, {y:.1f} m"))

    def view_area(self):
        """What the canvas shows, as a shapely box in the map frame."""
        import shapely

        a = self.canvas.to_map(0, self.canvas.size.height - 1)
        b = self.canvas.to_map(self.canvas.size.width - 1, 0)
        return shapely.box(*np.minimum(a, b), *np.maximum(a, b))

    def add_summary(self, vehicle, index: int) -> None:
        side = VehiclePanel(vehicle, id=f"vehicle-summary-{index}", classes="vehicle-summary")
        self.query_one("#side").mount(side)

    def show_vehicle(self, state, frame) -> None:
        """Put a vehicle on the map where ``frame`` (a FrameEstimate) puts its local
        position, with its trail; nothing while it has no local position."""
        if not all(np.isfinite(state.local_ned_m)):
            return
        n, e, d = state.local_ned_m
        x, y = (float(v) for v in frame.to_map(np.array([e, n, -d]))[:2])
        trail = self._trails.setdefault(state.system_id, [])
        trail.append((x, y))
        del trail[:-TRAIL_POINTS]
        heading = (state.yaw_deg - frame.yaw_deg) % 360 if np.isfinite(state.yaw_deg) else 0.0
        self.scene.vehicles[state.system_id] = VehicleMark((x, y), heading, str(state.system_id), trail)
        if self.following == state.system_id:
            self.canvas.centre_on((x, y))

    def follow(self, system_id: int | None) -> bool:
        """Centre on vehicle ``system_id`` and keep it centred as it moves (None: stop).
        False where that vehicle is not on the map yet."""
        if system_id is None:
            self.following = None
            return True
        mark = self.scene.vehicles.get(system_id)
        if mark is None:
            return False
        self.following = system_id
        self.canvas.centre_on(mark.xy_m)
        return True
