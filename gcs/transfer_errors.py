"""How a mission, fence or rally transfer fails: one type per outcome, each with its exit code.

Shared by the mission protocol (``gcs.mission_transfer``) and the older point protocols
(``gcs.point_protocol``), so a caller handles one family whichever carried the items.
"""

from __future__ import annotations

from planning.errors import ExitCode, VantageError


class TransferError(VantageError):
    """A transfer that did not complete; ``retries`` and ``seconds`` say what it spent."""

    exit_code = ExitCode.TIMEOUT

    def __init__(self, message: str, result: int | None = None) -> None:
        super().__init__(message)
        self.result = result  # the MAV_MISSION_RESULT of a rejection
        self.retries = 0
        self.seconds = 0.0


class TransferTimeout(TransferError):
    exit_code = ExitCode.TIMEOUT


class TransferRejected(TransferError):
    exit_code = ExitCode.REJECTED


class VerificationFailed(TransferError):
    exit_code = ExitCode.VERIFY_FAILED


class TransferCancelled(TransferError):
    exit_code = ExitCode.CANCELLED


class UnsupportedItems(TransferRejected):
    """The autopilot's release cannot take some items; refused before anything is sent."""
