"""Errors that reach an operator as one clear line.

Every floor raises these (never a bare ``ValueError`` for bad input) so that the CLI and
the TUI can print the message and pick an exit code without a traceback.
"""

from __future__ import annotations


class VantageError(Exception):
    """Base of every error Vantage reports to a user; ``exit_code`` is the CLI's."""

    exit_code = 1


class InputError(VantageError):
    """A file, a field or an argument is malformed; the message names it and what was expected."""

    exit_code = 2


class NoSolutionError(VantageError):
    """The input is valid but the planner found nothing feasible (e.g. no perch in range)."""

    exit_code = 3
