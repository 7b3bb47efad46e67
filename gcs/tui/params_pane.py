"""The Parameters tab: the vehicle's whole parameter list, searched, and a value edited
only after a confirmation that names the old and the new value.

The pane owns its workers (the fetch and each set run in threads, as Textual's own
widgets own theirs) and posts ``ParamsPane.Changed`` when the vehicle has confirmed a
new value; the fetch is ``gcs.params.ParamClient.fetch_all``, the same one
``vantage param`` uses, so the tab and the command line agree under loss.
"""

from __future__ import annotations

import fnmatch
import time

from textual import work
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.message import Message
from textual.widgets import DataTable, Input, ProgressBar, Static

from gcs.param_file import format_value
from gcs.params import ParamClient, ParamValue
from gcs.tui.modals import ConfirmScreen, ValueScreen

PROGRESS_EVERY_S = 0.1


class ParamsPane(Vertical):
    class Changed(Message):
        def __init__(self, name: str, before: float, after: float) -> None:
            super().__init__()
            self.name, self.before, self.after = name, before, after

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.vehicle = None
        self.params: dict[str, ParamValue] = {}

    def compose(self) -> ComposeResult:
        yield Static("F fetches the vehicle's parameters; enter on a row edits it", id="params-status")
        yield Input(placeholder="search: a name or a pattern (FS_*)", id="params-search")
        yield ProgressBar(total=1, id="params-progress", show_eta=False)
        yield DataTable(id="params-table", cursor_type="row")

    def on_mount(self) -> None:
        self.query_one(DataTable).add_columns("name", "value", "type")

    def status(self, text: str) -> None:
        self.query_one("#params-status", Static).update(text)

    # --- fetching --------------------------------------------------------------------------
    def fetch(self, vehicle) -> None:
        self.vehicle = vehicle
        self.status("fetching the parameter list...")
        self._fetch()

    @work(thread=True, exclusive=True, group="params")
    def _fetch(self) -> None:
        """The bar is moved ten times a second at most: ``call_from_thread`` waits for the UI,
        and once per PARAM_VALUE it had made ArduCopter SITL's 1197-parameter fetch take
        5.5 s in the TUI; throttled, 0.6 s (measured in one run)."""
        client = ParamClient(self.vehicle.link, self.vehicle.info)
        bar = self.query_one("#params-progress", ProgressBar)
        shown_at = [0.0]

        def progress(n: int, total: int) -> None:
            now = time.monotonic()
            if n == total or now - shown_at[0] >= PROGRESS_EVERY_S:
                shown_at[0] = now
                self.app.call_from_thread(bar.update, total=total, progress=n)

        try:
            params = client.fetch_all(progress=progress)
        except Exception as exc:
            self.app.call_from_thread(self.status, f"[red]parameter list failed:[/] {exc}")
            return
        self.app.call_from_thread(self._show, params, client.retries)

    def _show(self, params: dict[str, ParamValue], retries: int) -> None:
        self.params = params
        self.status(f"{len(params)} parameters ({retries} re-requested); enter on a row edits it")
        self._fill()

    def _fill(self) -> None:
        pattern = self.query_one("#params-search", Input).value.strip().upper() or "*"
        if not any(c in pattern for c in "*?["):
            pattern = f"*{pattern}*"
        table = self.query_one(DataTable)
        table.clear()
        for name, p in self.params.items():
            if fnmatch.fnmatchcase(name, pattern):
                table.add_row(name, format_value(p), "int" if p.is_integer else "real", key=name)

    def on_input_changed(self, event: Input.Changed) -> None:
        if event.input.id == "params-search":
            self._fill()

    # --- editing ---------------------------------------------------------------------------
    def on_data_table_row_selected(self, event: DataTable.RowSelected) -> None:
        name = str(event.row_key.value)
        p = self.params.get(name)
        if p is None or self.vehicle is None:
            return

        def confirmed(value: float | None) -> None:
            if value is None:
                return
            question = f"Set {name} from {format_value(p)} to {value:g} on the vehicle?"
            self.app.push_screen(ConfirmScreen(question), lambda yes: yes and self._set(name, p.value, value))

        self.app.push_screen(ValueScreen(name, format_value(p)), confirmed)

    @work(thread=True, group="params")
    def _set(self, name: str, before: float, value: float) -> None:
        client = ParamClient(self.vehicle.link, self.vehicle.info)
        client.types[name] = self.params[name].type
        try:
            after = client.set(name, value)
        except Exception as exc:
            self.app.call_from_thread(self.status, f"[red]{name} not set:[/] {exc}")
            return
        old = self.params[name]
        self.params[name] = ParamValue(name, after, old.type, old.index)
        self.app.call_from_thread(self._fill)
        self.app.call_from_thread(self.status, f"{name} {before:g} -> {after:g}, confirmed by the vehicle")
        self.post_message(self.Changed(name, before, after))
