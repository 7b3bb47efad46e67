"""The record a flown procedure leaves, wherever it was flown from (``vantage run``,
``vantage demo``, the TUI): ``procedure.json`` (the result, its state log and stage times,
naming the session's telemetry log) and ``landing.png`` (the last landing check), in one
folder. Written whole or not at all, mode 0600: a flight record is the operator's."""

from __future__ import annotations

from pathlib import Path

from gcs.json_text import dumps
from planning.atomic_file import write_text_atomic

RESULT_FILE = "procedure.json"
PICTURE_FILE = "landing.png"


def write_procedure_record(out_dir: Path, proc, result, city, tlog: Path | None = None) -> dict[str, str]:
    """Write the record of ``proc``'s run into ``out_dir``; the files written, by kind."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    files = {"result": str(out_dir / RESULT_FILE)}
    record = {**result.as_dict(), "tlog": str(tlog) if tlog else None}
    write_text_atomic(out_dir / RESULT_FILE, dumps(record) + "\n", private=True)
    if tlog is not None:
        files["tlog"] = str(tlog)
    if proc.last_check is not None:
        from perception.picture import draw_landing_report

        xyz, report = proc.last_check
        files["landing_png"] = str(draw_landing_report(xyz, report, city, out_dir / PICTURE_FILE))
    return files
