"""The Mission tab: the planned mission's items, and what the vehicle holds beside it.

Upload, download and clear run in workers (``VantageApp``) and report progress here; a
download is compared item by item with the plan (``same_items``, the same comparison the
upload's verification uses), so the operator sees the first difference, not a guess.
"""

from __future__ import annotations

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import DataTable, ProgressBar, Static

from missions.items import Mission


class MissionPane(Vertical):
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

    def status(self, text: str) -> None:
        self.query_one("#mission-status", Static).update(text)

    def progress(self, done: int, total: int) -> None:
        self.query_one("#mission-progress", ProgressBar).update(total=max(total, 1), progress=done)
