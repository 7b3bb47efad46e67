"""The signals that end a command the way Ctrl-C does, so its clean-up always runs.

SIGTERM (a supervisor or ``kill``), SIGHUP (the terminal closed) and SIGINT raise
KeyboardInterrupt in the main thread. SIGINT is set here too because a program started in
the background by a non-interactive shell (``vantage sitl-rig … &``) inherits SIGINT
ignored, and Python then installs no handler of its own: ``kill -INT PID`` did nothing,
and a bare SIGTERM killed the process at once, leaving its SITL and payload running.
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


@contextlib.contextmanager
def stop_signals_as_ctrl_c() -> Iterator[None]:
    def raise_interrupt(signum, _frame):
        raise KeyboardInterrupt(signal.Signals(signum).name)

    previous = {sig: signal.signal(sig, raise_interrupt) for sig in STOP_SIGNALS}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
