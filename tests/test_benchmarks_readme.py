"""Every measured table in ``benchmarks/README.md`` says when and at which commit it was
recorded, and the pages of ``docs/`` link to them rather than hold their own."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RECORDED = re.compile(r"^\s*\*Recorded \d{4}-\d{2}-\d{2}, commit [0-9a-f]{7,40}, on .+\*$")


def _tables(lines: list[str]) -> list[int]:
    """The index of each table's header row."""
    return [
        i
        for i, line in enumerate(lines[:-1])
        if line.lstrip().startswith("|")
        and re.match(r"^\s*\| ?-", lines[i + 1])
        and not (i and lines[i - 1].lstrip().startswith("|"))
    ]


def test_every_measured_table_names_its_day_and_commit():
    lines = (REPO / "benchmarks" / "README.md").read_text().splitlines()
    tables = _tables(lines)
    assert len(tables) >= 20
    unmarked = [lines[i] for i in tables if not (i >= 2 and RECORDED.match(lines[i - 2]))]
    assert not unmarked, unmarked


def test_the_docs_link_to_the_measurements_instead_of_holding_them():
    """A table in docs/ with a measured time or rate in it belongs in benchmarks/README.md."""
    timing = re.compile(r"\|\s*[\d.,]+ ?(?:(?:s|ms|MB/s)\b|%)")
    for page in (REPO / "docs").rglob("*.md"):
        lines = page.read_text().splitlines()
        for i in _tables(lines):
            rows = []
            for line in lines[i + 2 :]:
                if not line.lstrip().startswith("|"):
                    break
                rows.append(line)
            measured = [r for r in rows if timing.search(r)]
            assert not measured, f"{page.relative_to(REPO)}: {measured[0]}"
