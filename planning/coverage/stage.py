"""The coverage planner's stages, in the order they run: one vocabulary for progress, for
the timings a plan reports and for the command line's and the TUI's bars."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from enum import StrEnum

from planning.timing import StageTimer


class Stage(StrEnum):
    """A stage's value is its key in ``CoveragePlan.timing_s``."""

    SAMPLING = "sampling"
    VISIBILITY = "visibility"
    VIEWS = "stage1_views"
    SELECTION = "stage2_selection"
    ALTITUDE = "stage2_altitude"
    MERGE = "merge"  # tiled plans only: the tiles' vantage sets made one cover
    SEQUENCING = "sequencing"
    PATHS = "paths"
    VERIFICATION = "verification"

    @property
    def label(self) -> str:
        return _LABELS.get(self, self.value)

    @property
    def number(self) -> int:
        """1-based position in the plan, for a progress bar over the whole plan."""
        return list(Stage).index(self) + 1


_LABELS = {
    Stage.VIEWS: "stage I (PSO)",
    Stage.SELECTION: "stage II (selection)",
    Stage.ALTITUDE: "stage II (altitude)",
}

# (stage, done, total): a stage starts at (0, 1) and ends at (1, 1); a tiled stage counts
# its tiles instead, (k, tiles) as each one finishes
Progress = Callable[[Stage, int, int], None]


class StageRun:
    """A plan's timer and progress together, so every stage is both timed and announced."""

    def __init__(self, progress: Progress | None = None) -> None:
        self.timer = StageTimer()
        self.say: Progress = progress or (lambda stage, done, total: None)

    @contextmanager
    def stage(self, stage: Stage) -> Iterator[None]:
        self.say(stage, 0, 1)
        with self.timer.stage(stage.value):
            yield
        self.say(stage, 1, 1)

    @contextmanager
    def timed(self, stage: Stage) -> Iterator[None]:
        """Timed only: a tiled stage reports its own per-tile progress."""
        with self.timer.stage(stage.value):
            yield
