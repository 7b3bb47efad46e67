"""The Landing tab: perch-and-stare run in this widget's own worker, the scan and the zone
verdict drawn as the procedure checks them, and the approval modal, the only way the UI
commands a descent. While it runs, a line says the stage, its time, what it waits for and
how far the guided target is; a stage past its budget (``stage_budget``) is said once in
the log. Each transition, and the end, goes to the log and the app's title as a ``Note``.
At the end the run's record is written as ``vantage run`` writes it (``procedure.json``,
``landing.png``) and its outcome shown with its numbers; ``result`` holds it."""

from __future__ import annotations

import threading
import time
from pathlib import Path

from textual import work
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.widgets import Static

from gcs.procedure_record import write_procedure_record
from gcs.tui.cloud_view import CloudView
from gcs.tui.modals import ApprovalScreen
from gcs.tui.note import Note
from gcs.tui.procedure_outcome import outcome_text
from missions.procedures.stage_budget import overtime
from missions.procedures.state import State

STAGE_CHECK_S = 1.0


class LandingPane(Horizontal):
    def __init__(self, city, **kwargs) -> None:
        super().__init__(**kwargs)
        self.city = city
        self.procedure = None
        self.result = None  # the last run's ProcedureResult, once it has ended
        self._stage: tuple[State, float, int] | None = None  # state, wall and vehicle clock at entry
        self._stage_said = False  # its overtime has been said

    def compose(self) -> ComposeResult:
        yield CloudView(id="cloud")
        with Vertical(id="landing-side"):
            yield Static("", id="stage")
            yield Static("no scan yet: r runs perch-and-stare", id="verdict")

    def on_mount(self) -> None:
        self.set_interval(STAGE_CHECK_S, self._watch_stage)

    @property
    def running(self) -> bool:
        return self.procedure is not None and self.result is None

    def run(self, spec, vehicle, out_dir, target=None, home_map_m=None, tlog=None, truth=None) -> None:
        """Fly ``spec``'s procedure with ``vehicle``; the operator approves in the modal.
        The scans and the record go to ``out_dir``; ``tlog``: the session's telemetry log,
        named in the record; ``truth()``: where the vehicle truly is in the map frame (a
        simulator's), for the landed error."""
        self.result, self._stage = None, None
        out_dir = Path(out_dir)
        self.procedure = spec.build(
            vehicle,
            self.city,
            out_dir / "scans",
            lambda request: self._approve(request, spec.check),
            target=target,
            home_map_m=home_map_m,
            on_transition=lambda t: self.app.call_from_thread(self._transition, t),
        )
        self.post_message(Note(f"the scans are saved in {out_dir / 'scans'}/, the record in {out_dir}/"))
        self._run(out_dir, tlog, truth)

    def abort(self) -> bool:
        """Cancel a running procedure (it holds the vehicle); False if none runs."""
        if not self.running:
            return False
        self.procedure.cancel()
        return True

    @work(thread=True, exclusive=True, group="procedure")
    def _run(self, out_dir: Path, tlog, truth) -> None:
        proc = self.procedure
        result = proc.run()
        truth_map_m = truth() if truth is not None else None
        try:
            files = write_procedure_record(out_dir, proc, result, self.city, tlog)
        except Exception as exc:  # the flight is over; a record that failed is said, not raised
            files = {}
            self.app.call_from_thread(self.post_message, Note(f"[red]the record was not written:[/] {exc}"))
        self.app.call_from_thread(self._finished, result, files, truth_map_m)

    def _transition(self, t) -> None:
        self._stage = (t.state, time.monotonic(), self.procedure.vehicle.state.boot_ms)
        self._stage_said = False
        if t.state.shows_a_verdict and self.procedure.last_check is not None:
            xyz, report = self.procedure.last_check
            self.query_one(CloudView).show(xyz, report, self.city)
            self.query_one("#verdict", Static).update(
                f"{'LAND' if report.land else 'DO NOT LAND'}: {report.reason}"
            )
        self.post_message(Note(f"[yellow]{t.state}[/] {t.reason}", f"{t.state}: {t.reason}"))

    def stage_line(self) -> tuple[str, str | None]:
        """The running stage's line, and its overtime (None within budget)."""
        if not self.running or self._stage is None:
            return "", None
        state, wall0, boot0 = self._stage
        proc = self.procedure
        wall_s = time.monotonic() - wall0
        boot = proc.vehicle.state.boot_ms
        vehicle_s = (boot - boot0) / 1000 if boot0 >= 0 and boot >= boot0 else None
        parts = [f"[b]{state}[/] {wall_s:.0f} s"]
        if proc.watch.waiting_for:
            parts.append(f"waiting for: {proc.watch.waiting_for}")
        offset = proc.target_offset_m()
        if offset is not None:
            parts.append(f"{offset:.1f} m from the guided target")
        return " | ".join(parts), overtime(state, wall_s, vehicle_s)

    def _watch_stage(self) -> None:
        line, late = self.stage_line()
        if late is not None:
            line += f"\n[b yellow]{late}[/]"
            if not self._stage_said:
                self._stage_said = True
                waiting = self.procedure.watch.waiting_for or "the next transition"
                self.post_message(Note(f"[b yellow]{late}[/]; waiting for: {waiting}"))
        self.query_one("#stage", Static).update(line)

    def _finished(self, result, files: dict[str, str], truth_map_m) -> None:
        self.result = result
        self.query_one("#stage", Static).update("")
        text = outcome_text(result, files, truth_map_m)
        self.query_one("#verdict", Static).update(text)
        self.post_message(Note(text, f"{result.outcome}: {result.reason}"))

    def _approve(self, request, check) -> bool:
        """Called from the procedure's thread: show the modal, wait for the key (no key
        while the app shuts down is a no)."""
        done, answer = threading.Event(), []

        def ask() -> None:
            self.app.query_one("#tabs").active = "landing"
            screen = ApprovalScreen(request, check.match, check.zone)
            self.app.push_screen(screen, lambda ok: (answer.append(bool(ok)), done.set()))

        self.app.call_from_thread(ask)
        while not done.wait(0.2):
            if not self.app.is_running:
                return False
        return answer[0]
