"""The perch-and-stare procedure's vocabulary: the states it passes through and the outcomes
it ends in. String enums, so a transition prints and serialises as its name (the log, the
JSON result, the TUI) while code compares members, not text."""

from __future__ import annotations

import enum

from planning.errors import ExitCode


class State(enum.StrEnum):
    """Where the procedure is; each transition into one is logged with its reason."""

    PLANNING = "planning"
    ORIGIN = "origin"  # setting the EKF origin at home (no GPS)
    UPLOADING = "uploading"
    ARMING = "arming"
    TAKEOFF = "takeoff"
    APPROACH = "approach"
    SCANNING = "scanning"
    TURNING = "turning"  # turning in the hover for a second look
    SECOND_LOOK = "second_look"
    CHECKING = "checking"
    APPROVAL = "approval"
    DESCENDING = "descending"
    RECHECKING = "rechecking"
    LANDING = "landing"
    POINTING = "pointing"
    PERCHING = "perching"
    NEXT_PERCH = "next_perch"
    HOLD = "hold"  # asking again, or the safe stop's hold
    RTL = "rtl"  # the safe stop's return to launch
    RELEASED = "released"  # someone else flies the vehicle; nothing more is commanded
    DONE = "done"

    @property
    def shows_a_verdict(self) -> bool:
        """A state in which the operator is looking at (or acting on) the last check."""
        return self in (State.APPROVAL, State.HOLD, State.LANDING)


class Outcome(enum.StrEnum):
    """How a run ended."""

    PERCHING = "perching"
    ABORTED = "aborted"
    FAILED = "failed"
    LINK_LOST = "link_lost"
    TAKEN_OVER = "taken_over"  # the operator (or a failsafe) switched to a mode of its own

    @property
    def exit_code(self) -> ExitCode:
        """How the run ended, as the shell sees it (the README's exit-code table)."""
        return {
            Outcome.PERCHING: ExitCode.OK,
            Outcome.ABORTED: ExitCode.CANCELLED,
            Outcome.TAKEN_OVER: ExitCode.CANCELLED,
            Outcome.LINK_LOST: ExitCode.NO_VEHICLE,
            Outcome.FAILED: ExitCode.NOT_FEASIBLE,
        }[self]
