"""One meaning per exit code, the same in the code and in the table of docs/exit-codes.md."""

from __future__ import annotations

import importlib
import pkgutil
import re
from pathlib import Path

import gcs
import missions
import perception
import planning
from planning.errors import ExitCode, VantageError

EXIT_CODES_PAGE = Path(__file__).resolve().parents[2] / "docs" / "exit-codes.md"


def _documented_codes() -> dict[int, str]:
    text = EXIT_CODES_PAGE.read_text(encoding="utf-8")
    table = text[text.index("| code | meaning |") :].split("\n\n")[0]
    return {int(m[1]): m[2] for m in re.finditer(r"^\| (\d+) \| (.+) \|$", table, re.M)}


def _all_subclasses(cls):
    for sub in cls.__subclasses__():
        yield sub
        yield from _all_subclasses(sub)


def test_the_docs_table_lists_every_exit_code_and_no_other():
    assert set(_documented_codes()) == {int(c) for c in ExitCode}


def test_every_error_type_exits_with_a_code_of_the_table():
    for package in (planning, perception, missions, gcs):
        for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
            if ".tui" not in info.name:  # Textual widgets need no importing for this
                importlib.import_module(info.name)
    errors = list(_all_subclasses(VantageError))
    assert len(errors) > 15
    for cls in errors:
        assert isinstance(cls.exit_code, ExitCode), f"{cls.__qualname__}.exit_code = {cls.exit_code!r}"


def test_a_bug_is_one_line_and_a_crash_log(tmp_path, monkeypatch, capsys):
    from gcs import cli

    def broken(args):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path))
    parser = cli.build_parser()
    monkeypatch.setattr(cli, "build_parser", lambda _selected=None: parser)
    args = parser.parse_args(["map", "info", "x.geojson"])
    monkeypatch.setattr(parser, "parse_args", lambda argv: args)
    args.func = broken
    assert cli.main(["map", "info", "x.geojson"]) == ExitCode.INTERNAL
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(
        "vantage: internal error: ZeroDivisionError: division by zero"
    )
    (log,) = (tmp_path / "vantage").iterdir()
    assert "Traceback" in log.read_text() and str(log) in err
