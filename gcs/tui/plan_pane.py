"""The Plan tab: the parameter forms, the perch and coverage planners run in this widget's
own workers, their progress and results, and the coverage missions' upload to simulated
planes. It posts what it planned (``PerchesPlanned``, ``CoveragePlanned``); the app puts
plans on the map. What the log should say (a failure, each upload) is a ``Note``."""

from __future__ import annotations

import numpy as np
from textual import work
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.message import Message
from textual.widgets import DataTable, Input, Label, ProgressBar, Select, Static

from gcs.tui.note import Note
from gcs.tui.params_form import ParamsForm
from missions.payload_protocols import CameraProtocol, GimbalProtocol
from planning.coverage.params import CoverageParams
from planning.coverage.stage import Stage
from planning.errors import VantageError
from planning.perch.params import PerchParams

AUTO = "auto"
AUTO_LABEL = "auto (the vehicle's release)"


class PlanPane(Horizontal):
    class PerchesPlanned(Message):
        def __init__(self, plan) -> None:
            super().__init__()
            self.plan = plan

    class CoveragePlanned(Message):
        def __init__(self, plan) -> None:
            super().__init__()
            self.plan = plan

    def __init__(self, city, vehicle_of=lambda: None, **kwargs) -> None:
        """``vehicle_of()``: the connected vehicle, whose release "auto" protocols follow."""
        super().__init__(**kwargs)
        self.city = city
        self._vehicle_of = vehicle_of
        self._uavs_asked = 0
        self.perch_plan = None
        self.coverage_plan = None
        self.coverage_area = None
        self.coverage_params = CoverageParams()
        self.uploads: list[dict] = []

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="forms"):
            with Horizontal(id="run-form"):
                yield Label("coverage interval m")
                yield Input("4.0", id="interval_m", type="number")
                yield Label("UAVs")
                yield Input("2", id="uavs", type="integer")
                yield Label("Ray workers (0: here)")
                yield Input("0", id="workers", type="integer")
            with Horizontal(id="protocol-form"):
                yield Label("gimbal")
                yield Select([(AUTO_LABEL, AUTO)] + [(g.value, g.value) for g in GimbalProtocol],
                             value=AUTO, allow_blank=False, id="gimbal")  # fmt: skip
                yield Label("camera")
                yield Select([(AUTO_LABEL, AUTO)] + [(c.value, c.value) for c in CameraProtocol],
                             value=AUTO, allow_blank=False, id="camera")  # fmt: skip
            yield Label("[b]perch[/] (thesis table 3.1)")
            yield ParamsForm(PerchParams, "perch", id="perch-params", classes="params")
            yield Label("[b]coverage[/] (thesis ch. 2)")
            yield ParamsForm(CoverageParams, "coverage", id="coverage-params", classes="params")
        with Vertical(id="plan-results"):
            yield ProgressBar(total=1, id="progress", show_eta=False)
            yield Static("P plans perches, C coverage of the map's view", id="plan-status")
            yield DataTable(id="results")

    def on_mount(self) -> None:
        self.query_one("#results", DataTable).add_columns("#", "what", "where", "detail")

    def status(self, text: str) -> None:
        self.query_one("#plan-status", Static).update(text)

    def _refused(self, exc: Exception) -> None:
        self.app.notify(str(exc), severity="error")
        self.status(f"[red]{exc}[/]")

    def _fail(self, text: str) -> None:
        self.status(f"[red]{text}[/]")
        self.post_message(Note(f"[red]plan failed:[/] {text}"))

    # --- perches ---------------------------------------------------------------------------
    def plan_perch(self, target) -> None:
        try:
            params = self.query_one("#perch-params", ParamsForm).value()
        except (ValueError, VantageError) as exc:
            self._refused(exc)
            return
        self.status("planning perches...")
        self._plan_perch(target, params)

    @work(thread=True, exclusive=True, group="plan")
    def _plan_perch(self, target, params) -> None:
        from planning.perch.planner import plan_perch

        try:
            plan = plan_perch(self.city, target, params)
        except Exception as exc:  # a planning failure is shown, never a crash
            self.app.call_from_thread(self._fail, str(exc))
            return
        self.app.call_from_thread(self._show_perches, plan)

    def _show_perches(self, plan) -> None:
        self.perch_plan = plan
        table = self.query_one("#results", DataTable)
        table.clear()
        for rank, p in enumerate(plan.perches, 1):
            d = p.as_dict(self.city.frame)
            table.add_row(str(rank), "perch", f"{d['lat']:.6f}, {d['lon']:.6f}",
                          f"roof {p.building_id}, {p.distance_m:.1f} m, corner {p.at_corner}")  # fmt: skip
        ms = sum(plan.timing_s.values()) * 1000
        self.status(f"{len(plan.perches)} perches in {ms:.0f} ms")
        self.post_message(self.PerchesPlanned(plan))

    # --- coverage --------------------------------------------------------------------------
    def plan_coverage(self, area) -> None:
        """Coverage of ``area`` (a shapely polygon in the map frame) with the forms' values."""
        try:
            interval, uavs = self._number("interval_m"), self._number("uavs", int)
            workers = self._ray_workers()
            params = self.query_one("#coverage-params", ParamsForm).value()
        except (ValueError, VantageError) as exc:
            self._refused(exc)
            return
        self.coverage_params, self.coverage_area, self._uavs_asked = params, area, uavs
        self.query_one("#progress", ProgressBar).update(total=len(Stage), progress=0)
        self.status("planning coverage of the view...")
        self._plan_coverage(area, interval, uavs, params, workers)

    def _number(self, field: str, cast=float):
        widget = self.query_one(f"#{field}", Input)
        try:
            value = cast(widget.value)
        except ValueError:
            raise ValueError(f"{field}: {widget.value!r} is not a number") from None
        if value <= 0:
            raise ValueError(f"{field} must be > 0")
        return value

    def _ray_workers(self) -> int:
        """0 plans in this process; N plans in tiles on a local Ray runtime of N workers."""
        text = self.query_one("#workers", Input).value.strip() or "0"
        if not text.isdigit():
            raise ValueError(f"workers: {text!r} is not a whole number (0 plans in this process)")
        return int(text)

    @work(thread=True, exclusive=True, group="plan")
    def _plan_coverage(self, area, interval, uavs, params, workers: int = 0) -> None:
        """In a child process (``child_process``): the plan's C libraries hold the GIL for
        seconds, which in this process would stall the GCS heartbeat."""
        from textual.worker import get_current_worker

        from gcs.tui.child_process import run_in_child
        from planning.coverage.planner import plan_coverage_on

        worker = get_current_worker()

        def progress(stage: Stage, done: int, total: int) -> None:
            self.app.call_from_thread(self._stage, stage, done, total)

        def ended() -> bool:
            return worker.is_cancelled or not self.app.is_running

        try:
            args = (workers, self.city, area, interval, uavs, params)
            plan = run_in_child(plan_coverage_on, args, progress, stop_when=ended)
        except Exception as exc:
            self.app.call_from_thread(self._fail, str(exc))
            return
        self.app.call_from_thread(self._show_coverage, plan)

    def _stage(self, stage: Stage, done: int, total: int) -> None:
        """The bar runs over the whole plan; a tiled stage counts its tiles in the text."""
        stages = len(Stage)
        self.query_one("#progress", ProgressBar).update(
            total=stages, progress=stage.number - 1 + (done / total if total else 1)
        )
        unit = "tours" if stage is Stage.PATHS else "tiles"
        tiles = f", {done}/{total} {unit}" if total > 1 else ""
        self.status(f"coverage: {stage.label} ({stage.number}/{stages}{tiles})")

    def _show_coverage(self, plan) -> None:
        if "tiles" in plan.notes:
            self.post_message(Note(f"coverage in tiles: {plan.notes['tiles']}"))
        self.coverage_plan = plan
        table = self.query_one("#results", DataTable)
        table.clear()
        for i, u in enumerate(plan.uavs, 1):
            ok = "within limits" if u.loop.check.ok else "LIMITS NOT MET"
            table.add_row(str(i), "UAV loop", f"{len(u.vantage_points)} photos", f"{u.length_m:.0f} m, {ok}")
        self.status(coverage_status(plan, self._uavs_asked, self.protocols()))
        for key, note in plan.notes.items():
            self.post_message(Note(f"coverage {key}: {note}"))
        self.post_message(self.CoveragePlanned(plan))

    def protocols(self) -> tuple[GimbalProtocol, CameraProtocol, str]:
        """The gimbal and camera protocols the missions use, and why: the fields' values,
        or with "auto" the newest the connected vehicle's release takes (v2 without one)."""
        from gcs.firmware_support import mission_protocols

        gimbal, camera = (str(self.query_one(f"#{f}", Select).value) for f in ("gimbal", "camera"))
        why = "as set"
        if AUTO in (gimbal, camera):
            v = self._vehicle_of()
            version = getattr(getattr(v, "missions", None), "firmware", None)
            if v is None or version is None:
                auto, why = ("v2", "v2"), "no vehicle's release known: v2 (PX4, ArduPilot 4.4 and later)"
            else:
                from gcs import flight_modes

                plane = flight_modes.is_plane(v.info.mav_type)
                auto = mission_protocols(v.autopilot, version, plane)
                why = f"for vehicle {v.info.system_id}'s {v.autopilot} {'.'.join(map(str, version))}"
            gimbal = auto[0] if gimbal == AUTO else gimbal
            camera = auto[1] if camera == AUTO else camera
        return GimbalProtocol(gimbal), CameraProtocol(camera), why

    def coverage_missions(self) -> list[dict]:
        """The last coverage plan's missions and fences, one per UAV, with ``protocols()``."""
        from missions.builders import coverage_missions

        if self.coverage_plan is None or not self.coverage_plan.uavs:
            return []
        turn = self.coverage_params.uav.turn_radius_min_m
        gimbal, camera, _why = self.protocols()
        built = coverage_missions(
            self.coverage_plan, self.city.frame, self.coverage_area, [], turn, gimbal=gimbal, camera=camera
        )
        return built.per_uav

    def coverage_views(self) -> tuple[np.ndarray, np.ndarray]:
        """The last plan's vantage points and their view directions (15 m), for the map."""
        views = [vp for u in self.coverage_plan.uavs for vp in u.vantage_points] if self.coverage_plan else []
        if not views:
            return np.zeros((0, 3)), np.zeros((0, 2, 3))
        at = np.array([v.position_m for v in views])
        return at, np.array([[v.position_m, v.position_m + 15.0 * np.asarray(v.view_dir)] for v in views])

    # --- to simulated planes ---------------------------------------------------------------
    def upload_coverage(self) -> None:
        if self.coverage_plan is None:
            self.app.notify("plan coverage first (C)", severity="warning")
            return
        self.status("uploading to two simulated planes...")
        self._upload_coverage(self.coverage_missions())

    @work(thread=True, exclusive=True, group="upload")
    def _upload_coverage(self, missions) -> None:
        from gcs.sim.plane_fleet import upload_to_simulated_planes

        try:
            uploads = upload_to_simulated_planes(self.city, missions)
        except Exception as exc:
            self.app.call_from_thread(self._fail, f"upload to simulated planes failed: {exc}")
            return
        self.app.call_from_thread(self._uploaded, uploads)

    def _uploaded(self, uploads: list[dict]) -> None:
        self.uploads = uploads
        ok = all(r["verified"] for r in uploads)
        self.status(
            f"uploaded {len(uploads)} transfers to simulated planes, "
            + ("all verified" if ok else "NOT all verified")
        )
        for r in uploads:
            self.post_message(
                Note(f"upload UAV {r['uav']} {r['type']}: {r['items']} items, verified {r['verified']}")
            )


FEW_POINTS = 20  # a view this sparse is a zoomed-in corner, not an area worth a plan


def coverage_status(plan, uavs_asked: int, protocols) -> str:
    """What the plan covers, of how many points, how many of the UAVs asked for fly (a
    vantage set smaller than the fleet leaves some on the ground), with which protocols."""
    n = int(plan.reachable.sum())
    points = f"{n} surface point{'s' if n != 1 else ''}"
    text = f"coverage {plan.coverage_fraction:.1%} of {points}"
    if n < FEW_POINTS:
        text += " [yellow](the view holds few: zoom out or lower the interval)[/]"
    flying = len(plan.uavs)
    text += f"; {flying} of {uavs_asked} UAVs fly" if flying < uavs_asked else f"; {flying} UAVs"
    if flying < uavs_asked:
        text += f" [yellow]({plan.notes.get('uavs', 'fewer vantage points than UAVs')})[/]"
    gimbal, camera, why = protocols
    return text + f"; gimbal {gimbal}, camera {camera} ({why}); {plan.timing_s.get('total', 0):.1f} s"
