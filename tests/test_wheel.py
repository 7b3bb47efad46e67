"""The wheel is the product: built from this checkout, installed into a fresh virtualenv
(its third-party packages borrowed from the test's own environment through a ``.pth``
line, which runs no ``.pth`` of theirs, so not this checkout's editable install), and
run from a folder outside the checkout: ``vantage demo`` on the bundled data it
carries, and a user's test file with the plugin its entry point installs."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.timeout(900)


def run(cmd, cwd, timeout=600, env=None):
    done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)
    assert done.returncode == 0, (
        f"{cmd}: exit {done.returncode}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    )
    return done


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(the fresh virtualenv's bin folder, a working folder outside the checkout)."""
    tmp = tmp_path_factory.mktemp("wheel")
    # built from the checkout's files alone (git's list): no build/ or egg-info left by an
    # editable install leaks into it
    source = tmp / "source"
    listed = run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"], REPO).stdout
    for name in filter(None, listed.split("\0")):
        if (REPO / name).is_file():
            (source / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / name, source / name)
    run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp), str(source)], tmp)
    wheel = next(tmp.glob("vantage-*.whl"))
    venv = tmp / "venv"
    run([sys.executable, "-m", "venv", "--without-pip", str(venv)], tmp)
    site = Path(sysconfig.get_path("purelib", vars={"base": str(venv), "platbase": str(venv)}))
    (site / "borrowed.pth").write_text(sysconfig.get_path("purelib") + "\n")
    run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(venv / "bin" / "python"),
            "install",
            "--no-deps",
            "-q",
            str(wheel),
        ],
        tmp,
    )
    work = tmp / "elsewhere"
    work.mkdir()
    return venv / "bin", work


def clean_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VANTAGE_SITL_DIR")}
    return env


def test_the_installed_package_is_the_wheels_not_the_checkouts(installed):
    bin_dir, work = installed
    out = run(
        [
            str(bin_dir / "python"),
            "-c",
            "import gcs, gcs.defaults as d; print(gcs.__file__); print(d.DATA_DIR)",
        ],
        work,
        env=clean_env(),
    )
    module, data = out.stdout.split()
    assert str(REPO) not in module and str(REPO) not in data, out.stdout
    assert (Path(data) / "procedures" / "parliament_house.toml").is_file()
    assert (Path(data) / "osm" / "singapore_cbd_buildings.geojson").is_file()
    share = bin_dir.parent / "share" / "vantage"
    assert (share / "examples" / "test_lossy_link.py").is_file() and (share / "docs" / "api.md").is_file()


def test_the_wheel_runs_the_demo_outside_the_checkout(installed):
    bin_dir, work = installed
    done = run([str(bin_dir / "vantage"), "demo", "--out", str(work / "out")], work, env=clean_env())
    assert "PERCH AND STARE: PERCHING" in done.stdout, done.stdout[-2000:]
    assert (work / "out" / "procedure.json").is_file() and (work / "out" / "coverage.png").is_file()


def test_a_users_test_file_passes_with_the_wheels_plugin(installed):
    bin_dir, work = installed
    shutil.copy(REPO / "examples" / "test_lossy_link.py", work)
    done = run(
        [str(bin_dir / "python"), "-m", "pytest", "-q", "-p", "no:cacheprovider", "test_lossy_link.py"],
        work,
        env=clean_env(),
    )
    assert "5 passed" in done.stdout, done.stdout[-2000:]
