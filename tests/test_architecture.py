"""The package's shape: data flows one way (api/viewer/cli -> core), no import cycles, and the
product imports no test harness.

Imports are read from the source (``ast``), so the test sees lazy imports inside functions and
``if TYPE_CHECKING:`` imports too: a panel that names its studio's class knows the whole studio.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
APP = ROOT / "app"
WEB = ("fastapi", "starlette", "uvicorn", "viser", "websockets")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {_module_name(p): p for p in APP.rglob("*.py")}


def _resolve(module: str, level: int, current: str, is_package: bool) -> str:
    if level == 0:
        return module
    base = current.split(".")
    base = base if is_package else base[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join([*base, module] if module else base)


def imports_of(name: str) -> set[str]:
    """Every module name ``name`` imports (``from pkg import sub`` counts as ``pkg.sub`` when
    ``sub`` is a module)."""
    path = MODULES[name]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(node.module or "", node.level, name, path.name == "__init__.py")
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                found.add(sub if sub in MODULES else target)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


GRAPH = {name: {m for m in imports_of(name) if m in MODULES and m != name} for name in MODULES}


def _cycles() -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def strongconnect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(GRAPH[v]):
            if w not in index:
                strongconnect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(GRAPH):
        if v not in index:
            strongconnect(v)
    return out


def test_the_graph_is_read():
    # The reader must see both module-level and lazy imports, or the checks below prove nothing.
    assert "app.core.designs" in GRAPH["app.api.routes.designs"] or any(
        m.startswith("app.core") for m in GRAPH["app.api.routes.designs"]
    )
    assert len(MODULES) > 50


def test_no_import_cycle_between_modules():
    assert _cycles() == []


def test_the_product_imports_no_test_helper():
    offenders = {
        name: sorted(m for m in imports_of(name) if m == "tests" or m.startswith("tests."))
        for name in MODULES
    }
    assert {k: v for k, v in offenders.items() if v} == {}


@pytest.mark.parametrize("layer", ["app.api", "app.viewer", "app.cli"])
def test_core_never_imports_an_outer_layer(layer):
    offenders = {
        name: sorted(m for m in GRAPH[name] if m.startswith(layer))
        for name in MODULES
        if name.startswith("app.core")
    }
    assert {k: v for k, v in offenders.items() if v} == {}


def test_core_imports_no_web_framework():
    offenders = {
        name: sorted(m for m in imports_of(name) if m.split(".")[0] in WEB)
        for name in MODULES
        if name.startswith("app.core")
    }
    assert {k: v for k, v in offenders.items() if v} == {}
