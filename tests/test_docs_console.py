"""Every console example in ``docs/`` marked runnable (a block opened with
```` ```console runnable ````) is run, and its output compared with the page's.

A ``$ `` line is a command, run from a folder outside the checkout that holds only links to
``data/`` and ``examples/``; ``vantage`` is the installed command and ``python`` this
interpreter. The lines after it are its output (stdout and stderr, in order), compared line
by line; ``...`` in a line stands for text that changes from run to run (a timing). A
last line ``(exit N)`` says the command ends with code N; without it, 0.
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"^```console runnable\n(.*?)^```$", re.S | re.M)
EXIT = re.compile(r"^\(exit (\d+)\)$")


def console_examples() -> list[tuple[str, list[tuple[str, list[str]]]]]:
    """Each runnable block: its page and line, and its (command, expected output lines)."""
    found = []
    for page in sorted((REPO / "docs").rglob("*.md")):
        text = page.read_text()
        for block in BLOCK.finditer(text):
            line = text[: block.start()].count("\n") + 1
            steps = []
            for chunk in re.split(r"^\$ ", block.group(1), flags=re.M)[1:]:
                command, *output = chunk.rstrip("\n").split("\n")
                steps.append((command, output))
            found.append((f"{page.relative_to(REPO)}:{line}", steps))
    return found


def matches(expected: str, actual: str) -> bool:
    pattern = ".*".join(re.escape(part) for part in expected.split("..."))
    return re.fullmatch(pattern, actual) is not None


EXAMPLES = console_examples()


def test_the_docs_hold_runnable_examples():
    assert sum(len(steps) for _, steps in EXAMPLES) >= 4, EXAMPLES  # the marker is not lost


@pytest.mark.parametrize(("where", "steps"), EXAMPLES, ids=[e[0] for e in EXAMPLES])
def test_a_console_example_in_the_docs_runs_as_printed(where, steps, tmp_path):
    """A block's commands run in order in one folder: a step may read what one before wrote."""
    for name in ("data", "examples"):
        (tmp_path / name).symlink_to(REPO / name)
    for command, expected in steps:
        _run_and_compare(where, command, expected, tmp_path)


def _run_and_compare(where: str, command: str, expected: list[str], folder: Path) -> None:
    argv = shlex.split(command)
    argv[0] = {"vantage": str(Path(sys.executable).with_name("vantage")), "python": sys.executable}[argv[0]]
    code = 0
    if expected and EXIT.match(expected[-1]):
        code = int(EXIT.match(expected[-1]).group(1))
        expected = expected[:-1]
    done = subprocess.run(
        argv, cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120
    )
    actual = done.stdout.rstrip("\n").split("\n") if done.stdout.strip() else []
    assert done.returncode == code, f"{where}: `{command}` exited {done.returncode}\n{done.stdout}"
    assert len(actual) == len(expected), f"{where}: `{command}` printed\n{done.stdout}"
    for want, got in zip(expected, actual, strict=True):
        assert matches(want.rstrip(), got.rstrip()), f"{where}: `{command}`\n  page: {want}\n  run:  {got}"
