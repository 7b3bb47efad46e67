"""Ground stations Vantage is measured beside, run as separate programs.

MAVProxy is GPL: it is never imported. ``mavproxy_program()`` installs it (once) into its
own virtualenv, ``.venv-peers`` beside the repository's ``.venv``, and returns the path
of ``mavproxy.py``; ``MavproxyShell`` drives it through its console, as a user would type.
"""

from __future__ import annotations

import contextlib
import os
import queue
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PEERS_VENV = REPO / ".venv-peers"


def mavproxy_program() -> Path:
    exe = PEERS_VENV / "bin" / "mavproxy.py"
    if not exe.exists():
        print("installing MAVProxy into .venv-peers (a separate program, GPL)", file=sys.stderr, flush=True)
        subprocess.run([sys.executable, "-m", "venv", str(PEERS_VENV)], check=True)
        subprocess.run([str(PEERS_VENV / "bin" / "pip"), "install", "-q", "MAVProxy"], check=True)
    return exe


class MavproxyShell:
    """One MAVProxy process on ``master``; ``send`` types a command, ``wait_for`` reads its output."""

    def __init__(self, master: str) -> None:
        self._state = tempfile.TemporaryDirectory(prefix="mavproxy-")
        self.proc = subprocess.Popen(
            [str(mavproxy_program()), "--master", master, "--state-basedir", self._state.name],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            bufsize=1,
            start_new_session=True,  # its own process group: MAVProxy forks helpers
        )
        self.lines: queue.Queue[str] = queue.Queue()
        threading.Thread(target=self._pump, daemon=True).start()

    def _pump(self) -> None:
        for line in self.proc.stdout:
            self.lines.put(line.rstrip())

    def send(self, command: str) -> None:
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()

    def wait_for(self, text: str, timeout_s: float) -> str | None:
        deadline = time.monotonic() + timeout_s
        while (left := deadline - time.monotonic()) > 0:
            try:
                line = self.lines.get(timeout=left)
            except queue.Empty:
                return None
            if text in line:
                return line
        return None

    def close(self) -> None:
        """End MAVProxy and every helper it forked (they outlive a SIGTERM to the parent)."""
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.proc.pid, signal.SIGTERM)
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.proc.wait(timeout=5)
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.proc.pid, signal.SIGKILL)
        self.proc.wait(timeout=5)
        self._state.cleanup()
