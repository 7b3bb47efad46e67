"""Outputs are written whole or not at all, and an unwritable target is one clear error."""

from __future__ import annotations

import pytest

from planning.atomic_file import atomic_path, check_writable, writable_folder, write_text_atomic
from planning.errors import InputError


def test_a_writer_that_fails_halfway_leaves_the_old_file_and_no_litter(tmp_path):
    target = tmp_path / "uav1.plan"
    target.write_text("the previous mission\n")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half of a new miss")
        raise RuntimeError("the disk filled")
    assert target.read_text() == "the previous mission\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["uav1.plan"]
    write_text_atomic(target, "the new mission\n")
    assert target.read_text() == "the new mission\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["uav1.plan"]
    assert oct(target.stat().st_mode & 0o777) != oct(0o600)  # not mkstemp's private mode


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda d: d, "is a directory; give a file name"),
        (lambda d: d / "missing" / "plan.json", "does not exist"),
    ],
)
def test_unwritable_targets_are_named(tmp_path, make, message):
    with pytest.raises(InputError, match=message):
        check_writable(make(tmp_path))


def test_an_output_folder_that_is_a_file_is_refused(tmp_path):
    (tmp_path / "out").write_text("")
    with pytest.raises(InputError, match="is a file, not a folder"):
        writable_folder(tmp_path / "out")
    assert writable_folder(tmp_path / "a" / "b").is_dir()


def test_plan_coverage_refuses_a_directory_output_before_planning(tmp_path, capsys):
    from gcs.cli import main
    from tests.conftest import DATA

    scenario = str(DATA / "scenarios" / "thesis_4m.toml")
    assert main(["plan", "coverage", "--scenario", scenario, "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err == f"vantage: error: {tmp_path}: is a directory; give a file name to write\n"
