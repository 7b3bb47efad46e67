"""Where Vantage keeps what a session leaves behind (telemetry logs, crash logs)."""

from __future__ import annotations

import os
from pathlib import Path


def state_dir() -> Path:
    """``$XDG_STATE_HOME/vantage``, else ``~/.local/state/vantage`` (the XDG default)."""
    return Path(os.environ.get("XDG_STATE_HOME") or Path.home() / ".local" / "state") / "vantage"
