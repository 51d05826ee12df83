"""The import rules of ``app/``: layers that import only downwards, and no import cycle.

Every ``import`` and ``from ... import`` in every module counts, the ones inside functions too,
so an import deferred to run time cannot hide a dependency that runs the wrong way.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from app.config import ROOT

APP = ROOT / "app"

# The layers, lowest first. A unit is a top-level module or package of ``app``; a unit may
# import units of a lower layer and its own modules, never those of its own layer or above.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("app",),                                     # the version, in app/__init__.py
    ("app.errors", "app.signals"),
    ("app.yamlfile", "app.outputs"),
    ("app.resources",),                           # where the bundled and the user's files are
    ("app.config",),
    ("app.vocabulary",),                          # the words of the scene model
    ("app.scan", "app.cloud_io"),
    ("app.analysis",),                            # the engine
    ("app.understanding", "app.phrasing", "app.sim", "app.hardware", "app.evaluate",
     "app.fusion"),                               # successive scans fused, ids tracked
    ("app.routes", "app.describe", "app.speech", "app.sources", "app.streaming",
     "app.maps"),                                 # pictures of a scene model (matplotlib)
    ("app.haptics",),
    ("app.console",),
    ("app.trial",),
    ("app.commands",),
    ("app.cli",),
    ("app.__main__",),
)
LAYER = {unit: k for k, units in enumerate(LAYERS) for unit in units}

# What pure logic must never reach, even through a lower layer's future change.
FORBIDDEN = {
    "app.analysis": ("app.console", "app.speech", "app.hardware", "app.sim", "app.understanding",
                     "app.sources", "app.routes", "app.phrasing", "app.trial", "app.commands"),
    "app.understanding": ("app.console", "app.speech", "app.hardware", "app.sim", "app.sources",
                          "app.trial", "app.commands"),
    "app.phrasing": ("app.console", "app.speech", "app.hardware", "app.trial", "app.commands"),
    "app.routes": ("app.console", "app.speech", "app.hardware", "app.trial", "app.commands"),
    "app.fusion": ("app.console", "app.speech", "app.hardware", "app.sim", "app.sources",
                   "app.trial", "app.commands"),
}


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _unit(module: str) -> str:
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 1 else module


def _imports(path: Path) -> set[str]:
    """The ``app`` modules that ``path`` imports, anywhere in it."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "app")
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "app":
                found.update(f"app.{a.name}" if a.name != "__version__" else "app"
                             for a in node.names)
            elif node.module.split(".")[0] == "app":
                found.add(node.module)
    return found


def _graph() -> dict[str, set[str]]:
    return {_module_name(p): _imports(p) for p in sorted(APP.rglob("*.py"))}


GRAPH = _graph()


def test_every_unit_has_a_layer() -> None:
    units = {_unit(m) for m in GRAPH}
    assert units <= set(LAYER), f"units with no layer: {sorted(units - set(LAYER))}"


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_imports_only_run_downwards(module: str) -> None:
    unit = _unit(module)
    wrong = sorted(t for t in GRAPH[module]
                   if _unit(t) != unit and LAYER.get(_unit(t), 99) >= LAYER[unit])
    assert not wrong, f"{module} imports {wrong}, which are not below {unit}"
    banned = sorted(t for t in GRAPH[module]
                    if any(_unit(t) == b for b in FORBIDDEN.get(unit, ())))
    assert not banned, f"{module} (pure logic) imports {banned}"


def _resolve(name: str) -> str | None:
    """The module of the graph an import names (``app.x.y`` may be a name in ``app.x``)."""
    while name and name not in GRAPH:
        name = name.rpartition(".")[0]
    return name or None


def test_no_import_cycle() -> None:
    edges = {m: {r for t in ts if (r := _resolve(t)) and r != m} for m, ts in GRAPH.items()}
    # a package imports what its own __init__ re-exports: that edge is not a cycle
    edges = {m: {t for t in ts if not m.startswith(t + ".")} for m, ts in edges.items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for t in sorted(edges[m]):
            if state.get(t) == 1:
                cycle = stack[stack.index(t):] + [t]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if t not in state:
                visit(t)
        stack.pop()
        state[m] = 2

    for m in sorted(edges):
        if m not in state:
            visit(m)
