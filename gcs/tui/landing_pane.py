"""The Landing tab: perch-and-stare run in this widget's own worker, the scan and the zone
verdict drawn as the procedure checks them, and the approval modal, the only way the UI
commands a descent. Each transition, and the end, goes to the log and the app's title as a
``Note``; the run's result is ``result`` once it has ended."""

from __future__ import annotations

import threading

from textual import work
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.widgets import Static

from gcs.tui.cloud_view import CloudView
from gcs.tui.modals import ApprovalScreen
from gcs.tui.note import Note


class LandingPane(Horizontal):
    def __init__(self, city, **kwargs) -> None:
        super().__init__(**kwargs)
        self.city = city
        self.procedure = None
        self.result = None  # the last run's ProcedureResult, once it has ended

    def compose(self) -> ComposeResult:
        yield CloudView(id="cloud")
        yield Static("no scan yet: r runs perch-and-stare", id="verdict")

    @property
    def running(self) -> bool:
        return self.procedure is not None and self.result is None

    def run(self, spec, vehicle, work_dir, target=None, home_map_m=None) -> None:
        """Fly ``spec``'s procedure with ``vehicle``; the operator approves in the modal."""
        self.result = None
        self.procedure = spec.build(
            vehicle,
            self.city,
            work_dir,
            lambda request: self._approve(request, spec.check),
            target=target,
            home_map_m=home_map_m,
            on_transition=lambda t: self.app.call_from_thread(self._transition, t),
        )
        self._run()

    def abort(self) -> bool:
        """Cancel a running procedure (it holds the vehicle); False if none runs."""
        if not self.running:
            return False
        self.procedure.cancel()
        return True

    @work(thread=True, exclusive=True, group="procedure")
    def _run(self) -> None:
        result = self.procedure.run()
        self.app.call_from_thread(self._finished, result)

    def _transition(self, t) -> None:
        if t.state.shows_a_verdict and self.procedure.last_check is not None:
            xyz, report = self.procedure.last_check
            self.query_one(CloudView).show(xyz, report, self.city)
            self.query_one("#verdict", Static).update(
                f"{'LAND' if report.land else 'DO NOT LAND'}: {report.reason}"
            )
        self.post_message(Note(f"[yellow]{t.state}[/] {t.reason}", f"{t.state}: {t.reason[:60]}"))

    def _finished(self, result) -> None:
        self.result = result
        title = f"{result.outcome}: {result.reason[:60]}"
        self.post_message(Note(f"[b]{result.outcome.upper()}[/]: {result.reason}", title))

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
