"""The floors of the house hold: planning < perception < missions < gcs, and inside gcs the
command line and the TUI on top (the TUI never reaching into a command). An import that
runs upward, or a cycle among the modules' top-level imports, fails here with its path."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FLOORS = {"planning": 0, "perception": 1, "missions": 2, "gcs": 3}
TOP_OF_GCS = {"cmd", "tui", "cli"}  # gcs/cli.py, gcs/cmd/, gcs/tui/


def _modules() -> dict[str, Path]:
    return {
        ".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__"): p
        for floor in FLOORS
        for p in (ROOT / floor).rglob("*.py")
    }


def _imports(path: Path, top_level_only: bool) -> list[str]:
    """Absolute imports of the project's packages; ``top_level_only``: those run when the
    module is imported (not inside functions, nor under ``if TYPE_CHECKING``)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    found = []
    for node in nodes:
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        found += [n for n in names if n.split(".")[0] in FLOORS]
    return found


def _gcs_part(module: str) -> str:
    parts = module.split(".")
    return parts[1] if parts[0] == "gcs" and len(parts) > 1 else ""


def test_no_import_runs_upward():
    wrong = []
    for module, path in _modules().items():
        floor, part, where = module.split(".")[0], _gcs_part(module), path.relative_to(ROOT)
        for name in _imports(path, top_level_only=False):
            if FLOORS[name.split(".")[0]] > FLOORS[floor]:
                wrong.append(f"{where} imports {name}")
            elif _gcs_part(name) in TOP_OF_GCS and part not in TOP_OF_GCS:
                wrong.append(f"{where} imports {name} (the command line and TUI are on top)")
            elif _gcs_part(name) == "cmd" and part == "tui":
                wrong.append(f"{where} imports {name} (the TUI uses the library, not a command)")
    assert not wrong, "\n".join(wrong)


def test_no_cycle_among_top_level_imports():
    modules = _modules()
    graph = {m: {n for n in _imports(p, True) if n in modules and n != m} for m, p in modules.items()}
    state: dict[str, int] = {}  # 1 on the path being walked, 2 done
    cycles = []

    def walk(m: str, path: list[str]) -> None:
        state[m] = 1
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                cycles.append(" -> ".join([*path[path.index(n) :], n]))
            elif n not in state:
                walk(n, [*path, n])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            walk(m, [m])
    assert not cycles, "\n".join(cycles)
