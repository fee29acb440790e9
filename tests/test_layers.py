"""The package's layers import downward only (docs/architecture.md).

Order, bottom up: ``errors`` and ``progress``; ``models``; ``planning``; ``simulation``;
``checks``; ``outputs``; ``campaigns``; the command line (``cli``, ``__main__``) and the package's
``__init__``. A module-level import may name its own layer or one below. An import inside a
function may point upward only to draw a figure (``.plot()`` methods import
``antiswing.outputs.plots`` lazily, as python-control and hapsira do).

And the architecture's three rules (issue 17 part 5): no module over :data:`MAX_LINES` lines;
no private name (``_x``) imported from another module, at module level or inside a function
(make it public in the module that owns it), nor a private module other than the built
``antiswing._aot``; no circle among the module-level imports (those under ``if TYPE_CHECKING:``
run only for the type checker and are left out).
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
RANK = {"errors": 0, "progress": 0, "compiled": 0, **{k: i for i, k in enumerate(ORDER) if i >= 2}}
RANK.update({"__main__": RANK["cli"], "__init__": RANK["cli"]})
LAZY_UPWARD_OK = {"antiswing.outputs.plots"}
#: The most lines a module may have.
MAX_LINES = 800
#: The one private module that may be imported: the ahead-of-time kernels (built, not written).
PRIVATE_MODULES_OK = {"antiswing._aot"}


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


def _private(name: str) -> bool:
    """``_x`` but not ``__x__``."""
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _imported_names(tree: ast.AST, name: str, path: Path) -> list[tuple[str, str, int]]:
    """(module, name or "", line) of every ``antiswing`` import anywhere in ``tree`` (relative
    imports resolved against module ``name``, a package's ``__init__`` against itself)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: list[tuple[str, str, int]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                module = ".".join([*base, module] if module else base)
            if module == "antiswing" or module.startswith("antiswing."):
                found.extend((module, a.name, node.lineno) for a in node.names)
        elif isinstance(node, ast.Import):
            found.extend(
                (a.name, "", node.lineno)
                for a in node.names
                if a.name == "antiswing" or a.name.startswith("antiswing.")
            )
    return found


@pytest.mark.parametrize(("name", "path"), _modules(), ids=[m for m, _ in _modules()])
def test_no_module_is_over_the_line_limit(name: str, path: Path) -> None:
    n = len(path.read_text().splitlines())
    assert n <= MAX_LINES, f"{path.relative_to(PKG.parent)}: {n} lines > {MAX_LINES}"


def _private_attributes(tree: ast.AST, name: str) -> list[tuple[str, int]]:
    """(``module._x``, line) for every private attribute read off another ``antiswing``
    module bound to a name (``from antiswing.simulation import closedloop as cl``; ``cl._x``)."""
    known = {m for m, _ in _modules()}
    bound: dict[str, str] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for a in node.names:
                sub = f"{node.module}.{a.name}"
                if sub in known and sub != name:
                    bound[a.asname or a.name] = sub
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.asname and a.name in known and a.name != name:
                    bound[a.asname] = a.name
    return [
        (f"{bound[node.value.id]}.{node.attr}", node.lineno)
        for node in ast.walk(tree)
        if isinstance(node, ast.Attribute)
        and isinstance(node.value, ast.Name)
        and node.value.id in bound
        and _private(node.attr)
    ]


@pytest.mark.parametrize(("name", "path"), _modules(), ids=[m for m, _ in _modules()])
def test_no_private_name_is_imported_from_another_module(name: str, path: Path) -> None:
    """Neither ``from antiswing.x import _y`` (anywhere in the module) nor ``x._y`` of a module
    imported as ``x``."""
    tree = ast.parse(path.read_text())
    bad = [f"{path.name}:{line} reads {full}" for full, line in _private_attributes(tree, name)]
    for module, imported, line in _imported_names(tree, name, path):
        full = f"{module}.{imported}" if imported else module
        parts = full.split(".")
        private_module = next(
            (".".join(parts[: i + 1]) for i, p in enumerate(parts) if _private(p)), None
        )
        if private_module is None or private_module in PRIVATE_MODULES_OK:
            continue
        if module == name:
            continue  # (a module importing from itself crosses no boundary)
        bad.append(f"{path.name}:{line} imports {full}")
    assert not bad, "private names imported across modules: " + "; ".join(bad)


def _type_checking_only(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and (
        (isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING")
        or (isinstance(node.test, ast.Attribute) and node.test.attr == "TYPE_CHECKING")
    )


def _runtime_imports(tree: ast.Module) -> set[str]:
    """The ``antiswing`` modules that ``tree`` imports when it is imported (at module level,
    under any statement but a function, a class body's methods or ``if TYPE_CHECKING:``)."""
    known = {m for m, _ in _modules()}
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
                continue
            if _type_checking_only(child):
                for orelse in child.orelse:  # (``else:`` runs)
                    visit(orelse)
                continue
            if isinstance(child, ast.ImportFrom) and child.module and child.level == 0:
                for a in child.names:
                    sub = f"{child.module}.{a.name}"
                    found.add(sub if sub in known else child.module)
            elif isinstance(child, ast.Import):
                found.update(a.name for a in child.names)
            visit(child)

    visit(tree)
    return found & known


def import_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports at module level (itself left out)."""
    return {
        name: _runtime_imports(ast.parse(path.read_text())) - {name} for name, path in _modules()
    }


def find_circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def strong(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return out


def test_the_circle_finder_finds_circles() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert find_circles(graph) == [["a", "b", "c"]]
    assert find_circles({"a": {"b"}, "b": set()}) == []


def test_no_circle_among_module_level_imports() -> None:
    circles = find_circles(import_graph())
    assert not circles, "import circles: " + "; ".join(" <-> ".join(c) for c in circles)
