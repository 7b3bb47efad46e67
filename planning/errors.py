"""Errors that reach an operator as one clear line.

Every floor raises these (never a bare ``ValueError`` for bad input) so that the CLI and
the TUI can print the message and pick an exit code without a traceback.
"""

from __future__ import annotations

import enum


class ExitCode(enum.IntEnum):
    """What the shell sees when a ``vantage`` command ends: the table of docs/exit-codes.md,
    one meaning per code, the same for every command (a test holds the two together)."""

    OK = 0  # done and verified: perched, uploaded and read back, landing zone feasible
    INTERNAL = 1  # a bug: one line, and the traceback in a crash log
    BAD_INPUT = 2  # a file, an option or a value is malformed or out of range
    NOT_FEASIBLE = 3  # valid input, no solution or a failed flight: no perch, limits not met, do not land
    NO_VEHICLE = 4  # no vehicle heartbeat, or the link was lost
    TIMEOUT = 5  # the vehicle stopped answering a transfer, a parameter, a capture or a wait
    REJECTED = 6  # the vehicle rejected an item, or it was refused before sending (unsupported)
    VERIFY_FAILED = 7  # uploaded, but what was read back differs
    FTP_FAILED = 8  # a MAVLink FTP transfer failed (missing file, CRC mismatch, server error)
    COMMAND_REFUSED = 9  # a command refused or unanswered; a signing key not taken
    SITL_FAILED = 10  # ArduPilot SITL could not be found, started, or died
    CANCELLED = 130  # Ctrl-C, SIGTERM or a closed terminal; the operator aborted
    BROKEN_PIPE = 141  # the reader of the output went away (``| head``)


class VantageError(Exception):
    """Base of every error Vantage reports to a user; ``exit_code`` is the CLI's."""

    exit_code = ExitCode.INTERNAL


class InputError(VantageError):
    """A file, a field or an argument is malformed; the message names it and what was expected."""

    exit_code = ExitCode.BAD_INPUT


class TaskFailedError(VantageError):
    """A distributed task raised or its worker died; the message names the task (a tile)."""

    exit_code = ExitCode.NOT_FEASIBLE


class NoSolutionError(VantageError):
    """The input is valid but the planner found nothing feasible (e.g. no perch in range)."""

    exit_code = ExitCode.NOT_FEASIBLE
