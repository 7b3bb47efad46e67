"""The Mission tab: the planned mission's items, and what the vehicle holds beside it.

Upload, download and clear run in this widget's own worker and report progress here; a
download is compared item by item with the plan (``same_items``, the same comparison the
upload's verification uses), so the operator sees the first difference, not a guess. Each
transfer's outcome goes to the log as a ``Note``.
"""

from __future__ import annotations

import enum

from textual import work
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import DataTable, ProgressBar, Static

from gcs.tui.note import Note
from missions.items import Mission


class Transfer(enum.StrEnum):
    UPLOAD = "upload"
    DOWNLOAD = "download"
    CLEAR = "clear"


class MissionPane(Vertical):
    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.planned: Mission | None = None  # what an upload sends and a download is compared with

    def compose(self) -> ComposeResult:
        yield Static("no planned mission: plan perches (P) or coverage (C)", id="mission-status")
        yield ProgressBar(total=1, id="mission-progress", show_eta=False)
        yield DataTable(id="mission-items")

    def on_mount(self) -> None:
        self.query_one(DataTable).add_columns(
            "seq", "command", "frame", "lat", "lon", "alt m", "p1", "p2", "p3", "p4"
        )

    def show(self, mission: Mission, title: str) -> None:
        table = self.query_one(DataTable)
        table.clear()
        for seq, it in enumerate(mission.items):
            pos = it.has_position
            table.add_row(
                str(seq),
                it.name,
                str(it.frame),
                f"{it.lat_deg:.6f}" if pos else "",
                f"{it.lon_deg:.6f}" if pos else "",
                f"{it.z:.1f}",
                *(f"{p:g}" for p in it.params()),
            )
        self.status(f"{title}: {len(mission.items)} items")

    def show_plan(self, mission: Mission, title: str) -> None:
        self.planned = mission
        self.show(mission, title)

    def status(self, text: str) -> None:
        self.query_one("#mission-status", Static).update(text)

    def progress(self, done: int, total: int) -> None:
        self.query_one("#mission-progress", ProgressBar).update(total=max(total, 1), progress=done)

    @work(thread=True, exclusive=True, group="transfer")
    def transfer(self, vehicle, what: Transfer) -> None:
        """Upload the planned mission, download the vehicle's (shown, compared with the
        plan), or clear it; in a worker, with the progress on the bar."""
        from gcs.mission_transfer import same_items, wire_items

        def progress(_phase, done, total) -> None:
            self.app.call_from_thread(self.progress, done, total)

        try:
            if what == Transfer.UPLOAD:
                r = vehicle.upload(self.planned, progress=progress)
                verified = "verified" if r.verified else "NOT verified"
                text = f"uploaded {r.items} items, {verified} in {r.seconds:.1f} s"
            elif what == Transfer.DOWNLOAD:
                got = vehicle.missions.download(progress=progress)
                # what the vehicle holds, then how it compares with the plan (never with an
                # upload: a refused one sent nothing, and the vehicle kept what it had)
                text = f"vehicle holds {len(got.items)} items"
                if self.planned is not None:
                    c = vehicle.missions.conventions
                    diff = same_items(wire_items(self.planned, c), wire_items(got, c), c, sent_word="planned")
                    if len(got.items) != len(self.planned.items):
                        diff = f"{len(self.planned.items)} items planned"
                    text += ": same as the plan" if diff is None else f"; not the plan ({diff})"
                self.app.call_from_thread(self.show, got, "on the vehicle")
            else:
                vehicle.missions.clear()
                text = "vehicle's mission cleared"
        except Exception as exc:
            text = f"[red]{what} failed:[/] {exc}"
        self.app.call_from_thread(self.status, text)
        self.post_message(Note(f"mission {what}: {text}"))
