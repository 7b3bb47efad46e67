"""A command imports only what it uses: ``vantage --help`` and ``import gcs.cli`` pull in
none of the heavy libraries, and ``mission show`` none of the planners' (the times are
``benchmarks/cli_startup.py``'s, not asserted here)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from gcs import cli

HEAVY = ("open3d", "scipy", "ortools", "ray", "textual", "matplotlib", "trimesh", "pymavlink", "numpy")
PROBE = """
import contextlib, io, json, sys
from gcs import cli
with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):
    cli.main(sys.argv[1:])
print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))
"""


def imported_by(*argv: str) -> set[str]:
    out = subprocess.run([sys.executable, "-c", PROBE, *argv], capture_output=True, text=True, check=True)
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


def test_help_and_the_cli_module_import_nothing_heavy():
    assert not imported_by("--help") & set(HEAVY)
    assert not imported_by() & set(HEAVY)  # no command: the usage error, still light


def test_mission_show_imports_no_planner(tmp_path):
    from missions.formats import write_mission_file
    from tests.gcs.test_mission_transfer import flight_plan

    plan = tmp_path / "m.plan"
    write_mission_file(plan, {"mission": flight_plan(5)})
    heavy = imported_by("mission", "show", str(plan)) & {"open3d", "scipy", "ortools", "ray", "textual"}
    assert not heavy


@pytest.mark.parametrize("command", [c.name for c in cli.COMMANDS])
def test_each_commands_help_is_the_tables(command, capsys):
    """The one-line help lives in ``cli.COMMANDS``; a command's own module adds its options."""
    with pytest.raises(SystemExit) as done:
        cli.main([command, "--help"])
    assert done.value.code == 0
    assert "usage: vantage " + command in capsys.readouterr().out
