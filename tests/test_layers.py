"""The package's layers import downward only (docs/architecture.md).

Order, bottom up: ``errors`` and ``progress``; ``models``; ``planning``; ``simulation``;
``checks``; ``outputs``; ``campaigns``; the command line (``cli``, ``__main__``) and the package's
``__init__``. A module-level import may name its own layer or one below. An import inside a
function may point upward only to draw a figure (``.plot()`` methods import
``antiswing.outputs.plots`` lazily, as python-control and hapsira do).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import antiswing

PKG = Path(antiswing.__file__).parent
ORDER = [
    "errors",
    "progress",
    "models",
    "planning",
    "simulation",
    "checks",
    "outputs",
    "campaigns",
    "cli",
]
RANK = {
    "errors": 0,
    "progress": 0,
    "compiled": 0,
    "inputs": 0,
    **{k: i for i, k in enumerate(ORDER) if i >= 2},
}
RANK.update({"__main__": RANK["cli"], "__init__": RANK["cli"]})
LAZY_UPWARD_OK = {"antiswing.outputs.plots"}


def _layer(module: str) -> str:
    """``antiswing.planning.planner`` -> ``planning``; ``antiswing`` -> ``__init__``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _modules() -> list[tuple[str, Path]]:
    out = []
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG.parent).with_suffix("")
        name = ".".join(rel.parts)
        if name.endswith(".__init__"):
            name = name[: -len(".__init__")]
            if name == "antiswing":
                out.append((name, path))
                continue
        out.append((name, path))
    return out


def _imports(tree: ast.AST) -> list[tuple[str, bool, int]]:
    """(imported module, at module level?, line) for every ``antiswing`` import."""
    found: list[tuple[str, bool, int]] = []

    def visit(node: ast.AST, top: bool) -> None:
        for child in ast.iter_child_nodes(node):
            inner = top and not isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef)
            if isinstance(child, ast.ImportFrom) and child.module and child.level == 0:
                if child.module == "antiswing":
                    found.extend((f"antiswing.{a.name}", top, child.lineno) for a in child.names)
                elif child.module.startswith("antiswing."):
                    for a in child.names:  # ``from antiswing.outputs import plots``
                        sub = PKG.joinpath(*child.module.split(".")[1:], f"{a.name}.py")
                        mod = f"{child.module}.{a.name}" if sub.exists() else child.module
                        found.append((mod, top, child.lineno))
            elif isinstance(child, ast.Import):
                names = [a.name for a in child.names if a.name.startswith("antiswing.")]
                found.extend((n, top, child.lineno) for n in names)
            visit(child, inner)

    visit(tree, True)
    return found


def test_every_module_belongs_to_a_layer() -> None:
    for name, path in _modules():
        assert _layer(name) in RANK, f"{path}: no layer for {name}"


@pytest.mark.parametrize(("name", "path"), _modules(), ids=[m for m, _ in _modules()])
def test_imports_point_downward(name: str, path: Path) -> None:
    own = RANK[_layer(name)]
    for target, top, line in _imports(ast.parse(path.read_text())):
        layer = _layer(target)
        if layer == "__init__" or target == "antiswing.__version__":
            continue
        if RANK[layer] <= own:
            continue
        lazy_plot = not top and target in LAZY_UPWARD_OK
        assert lazy_plot, (
            f"{path.name}:{line} ({_layer(name)}) imports {target} ({layer}), a layer above"
        )
