"""The package layout shows the data flow, and the imports respect it: a lower layer never
imports an upper one, and no modules import each other in a cycle. Every import counts,
function-level and TYPE_CHECKING ones included (a function-level import that hides a cycle
is a cycle)."""

from __future__ import annotations

import ast
from pathlib import Path

import rcsim

PACKAGE = Path(rcsim.__file__).resolve().parent
LAYERS = {
    "rcsim.base": 0,
    "rcsim.model": 1, "rcsim.solvers": 1,
    "rcsim.laws": 2,
    "rcsim.io": 3,
    "rcsim.sim": 4,
    "rcsim.api": 5, "rcsim.analysis": 5,
    "rcsim.plotting": 6,
    "rcsim.experiments": 7,
    "rcsim.cli": 8,
    "rcsim": 9,
}
"""Rank of each part: base <- model, solvers <- laws <- io <- sim <- analysis <- plotting <-
experiments <- cli. Plotting draws stored results and never imports the experiments that
make them (STYLE 13)."""


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Every rcsim module ``path`` imports, anywhere in the file."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("rcsim")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("rcsim"):
                continue
            out.add(target)
            for alias in node.names:  # "from . import x" may import a module
                candidate = f"{target}.{alias.name}"
                if _exists(candidate):
                    out.add(candidate)
    return out


def _exists(module: str) -> bool:
    rel = Path(*module.split("."))
    root = PACKAGE.parent
    return (root / rel).with_suffix(".py").is_file() or (root / rel / "__init__.py").is_file()


def _rank(module: str) -> int:
    parts = module.split(".")
    for i in range(len(parts), 0, -1):
        key = ".".join(parts[:i])
        if key in LAYERS:
            return LAYERS[key]
    raise AssertionError(f"{module} is in no layer of the table")


def _graph() -> dict[str, set[str]]:
    return {_module_name(p): _imports(p) for p in PACKAGE.rglob("*.py")}


def test_every_module_is_in_a_layer():
    for module in _graph():
        _rank(module)


def test_no_lower_layer_imports_an_upper_one():
    upward = []
    for module, targets in _graph().items():
        for target in targets:
            # a package's __init__ re-exporting its own modules is not an upward import
            if target.startswith(module + ".") or module == target:
                continue
            if _rank(target) > _rank(module):
                upward.append(f"{module} (layer {_rank(module)}) imports {target} (layer {_rank(target)})")
    assert upward == []


def test_no_import_cycles():
    graph = _graph()
    # "import a.b" also imports the package a: count a package and its __init__'s own imports
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if nxt == node or nxt not in graph or node.startswith(nxt + ".") or nxt.startswith(node + "."):
                continue  # a module and the packages that contain it
            if state.get(nxt) == 1:
                cycles.append(stack[stack.index(nxt):] + [nxt] if nxt in stack else [node, nxt])
            elif not state.get(nxt):
                visit(nxt, stack + [nxt])
        state[node] = 2

    for node in sorted(graph):
        if not state.get(node):
            visit(node, [node])
    assert cycles == []
