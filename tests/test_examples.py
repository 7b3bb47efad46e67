"""The runnable examples, run as their users run them: from a folder outside the checkout,
with the installed package (and its pytest plugin, through its entry point)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(name: str, folder: Path, *args: str) -> str:
    """An example as a user runs it, from ``folder`` (outside the checkout); its output."""
    shutil.copy(EXAMPLES / name, folder)
    done = subprocess.run(
        [sys.executable, name, *args], cwd=folder, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return done.stdout


def test_connect_and_upload(tmp_path):
    out = run_example("connect_and_upload.py", tmp_path)
    assert "uploaded 11 items, verified True" in out


def test_plan_a_perch_and_write_its_mission(tmp_path):
    out = run_example("plan_perch_mission.py", tmp_path, "--out", "m")
    assert out.startswith("#1 roof ") and (tmp_path / "m" / "perch.plan").is_file()
    assert (tmp_path / "m" / "perch.waypoints").read_text().startswith("QGC WPL 110")
    # the file it wrote is one the command line reads back
    from missions.formats import read_mission_file

    assert len(read_mission_file(tmp_path / "m" / "perch.plan")["mission"].items) > 2


def test_a_scripted_perch_and_stare_on_the_simulator(tmp_path):
    out = run_example("perch_and_stare_sim.py", tmp_path, "--out", "run")
    assert "PERCHING: perched on perch 1" in out and "m from the zone centre (the simulator's truth)" in out
    assert (tmp_path / "run" / "procedure.json").is_file()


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


def test_land_check_a_cloud(tmp_path):
    out = run_example("land_check_cloud.py", tmp_path, "--out", "landing.png")
    assert "LAND: zone 0: flat and smooth" in out and (tmp_path / "landing.png").is_file()
    yaw = float(out.split("yaw ")[1].split(" deg")[0])
    assert abs(yaw - 4.0) < 1.0  # the match recovered the vehicle frame's turn


@pytest.mark.sitl_rig
def test_a_scripted_perch_and_stare_on_real_sitl(tmp_path):
    from tests.conftest import require_sitl

    require_sitl("copter")
    out = run_example("perch_and_stare_sitl.py", tmp_path, "--out", "run")
    assert "PERCHING: perched on perch 1" in out, out
    error_m = float(out.split("came down through the roof's height ")[1].split(" m")[0])
    assert error_m < 0.3  # by SITL's truth, after a frame 5 m and 5 degrees off the map
    assert (tmp_path / "run" / "procedure.json").is_file()
