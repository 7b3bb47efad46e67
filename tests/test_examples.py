"""The runnable examples, run as their users run them: from a folder outside the checkout,
with the installed package (and its pytest plugin, through its entry point)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_the_lossy_link_test_a_user_writes_passes_with_the_installed_plugin(tmp_path):
    shutil.copy(EXAMPLES / "test_lossy_link.py", tmp_path)
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "test_lossy_link.py"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert "5 passed" in run.stdout
