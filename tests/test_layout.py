"""The package layout's import rules, checked by parsing the sources.

Data flows one way, scene -> engine -> solve -> observe -> face (the command line, io,
simulation, plots), so:

- ``model`` imports neither scikit-fem nor ``annulus``;
- ``validation`` is imported only by the command-line layer (``annulus.cli``, ``annulus.bench``,
  ``annulus.figures`` and ``annulus.sweep``), and never imports it;
- the engine imports nothing from the solvers, scenes, observables or command line; the
  solvers nothing from scenes, observables or the command line; the scenes nothing from the
  observables or the command line;
- no ``annulus`` module imports itself through others: the import graph, function-local
  imports included, has no cycle.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
COMMAND_LINE = ("annulus.cli", "annulus.bench", "annulus.figures", "annulus.sweep")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Absolute names of every module ``path`` imports (relative imports resolved)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")
            base = base[: len(base) - node.level + 1] if node.level else []
            module = ".".join([*base, node.module] if node.module else base)
            found.add(module)
            found.update(f"{module}.{alias.name}" for alias in node.names)
    return found


def _edges(source: str, package: str, modules: set[str]) -> set[str]:
    """The ``modules`` that ``source`` (a module of ``package``) imports, at any depth.

    ``from x import name`` is an edge to ``x.name`` when that is a module, else to ``x``;
    importing a submodule runs its package's ``__init__`` too, but that is no edge here
    (every package would otherwise be a cycle with its submodules).
    """
    edges = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            edges.update(alias.name for alias in node.names if alias.name in modules)
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")
            base = base[: len(base) - node.level + 1] if node.level else []
            module = ".".join([*base, node.module] if node.module else base)
            for alias in node.names:
                full = f"{module}.{alias.name}"
                if full in modules:
                    edges.add(full)
                elif module in modules:
                    edges.add(module)
    return edges


def _graph(package: str = "annulus") -> dict[str, set[str]]:
    """Which modules of ``package`` each of its modules imports (:func:`_edges`)."""
    modules = {_module_name(p) for p in _modules(package)}
    graph = {}
    for path in _modules(package):
        name = _module_name(path)
        within = name if path.name == "__init__.py" else name.rpartition(".")[0]
        graph[name] = _edges(path.read_text(), within, modules)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of ``graph`` that hold a cycle (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while not component or component[-1] != v:
                component.append(stack.pop())
            if len(component) > 1 or v in graph.get(v, ()):
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _modules(package: str) -> list[Path]:
    return sorted((ROOT / package.replace(".", "/")).rglob("*.py"))


def _violations(package: str, forbidden: tuple[str, ...]) -> list[str]:
    return [f"{_module_name(p)} imports {m}" for p in _modules(package) for m in sorted(_imports(p))
            if any(m == f or m.startswith(f + ".") for f in forbidden)]


@pytest.mark.parametrize(("package", "forbidden"), [
    ("model", ("skfem", "annulus")),
    ("validation", COMMAND_LINE),
    ("annulus.engine", ("annulus.solve", "annulus.scenes", "annulus.observe", "validation",
                        *COMMAND_LINE)),
    ("annulus.solve", ("annulus.scenes", "annulus.observe", "validation", *COMMAND_LINE)),
    ("annulus.scenes", ("annulus.observe", "validation", *COMMAND_LINE)),
    ("annulus.observe", ("validation", *COMMAND_LINE)),
])
def test_import_rules(package, forbidden):
    assert _violations(package, forbidden) == []


def test_only_the_command_line_imports_validation():
    importers = {_module_name(p) for p in _modules("annulus")
                 if any(m == "validation" or m.startswith("validation.") for m in _imports(p))}
    assert importers
    assert all(any(i == c or i.startswith(c + ".") for c in COMMAND_LINE) for i in importers), \
        importers


def test_relative_imports_are_resolved():
    """``from .forms import`` counts as ``annulus.engine.forms``: no relative import slips by."""
    fake = ROOT / "annulus" / "engine" / "fvk.py"
    assert "annulus.engine.forms" in _imports(fake)
    assert "annulus.engine.linalg.factorize" in _imports(fake)


def test_no_import_cycle():
    """The annulus modules' import graph (function-local imports included) is acyclic."""
    assert _cycles(_graph()) == []


def test_a_cycle_is_found():
    """The cycle finder reports a cycle however deep, and an acyclic graph has none."""
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": set(), "d": {"a", "c"}}) == []


def test_function_local_imports_are_edges():
    """An import inside a function is an edge like one at the top of the module."""
    source = "from . import io\n\ndef f():\n    from .scenes.rims import tie_direction\n"
    modules = {"annulus.io", "annulus.scenes.rims", "annulus.scenes", "annulus"}
    assert _edges(source, "annulus", modules) == {"annulus.io", "annulus.scenes.rims"}


def _declares(key: ast.expr, value: ast.expr, keys: set[str]) -> bool:
    """A scene key mapped to a literal (a default, a type, a (type, help) pair)."""
    literal = (ast.Constant, ast.Tuple, ast.List, ast.Name)
    return isinstance(key, ast.Constant) and key.value in keys and isinstance(value, literal)


def _scene_key_tables(path: Path, keys: set[str]) -> list[int]:
    """Lines of dict literals in ``path`` declaring three or more scene keys.

    A record of computed values (``{"w": scene.w, ...}``) declares nothing and is not counted.
    """
    return [node.lineno for node in ast.walk(ast.parse(path.read_text()))
            if isinstance(node, ast.Dict)
            and sum(_declares(k, v, keys)
                    for k, v in zip(node.keys, node.values, strict=True)) >= 3]


def test_scene_keys_are_declared_once():
    """The face declares no table of scene keys: flags and id defaults come from ``Scene``."""
    from dataclasses import fields

    from annulus.scenes.scene import Scene

    keys = {f.name for f in fields(Scene)}
    face = [*_modules("annulus.cli"), ROOT / "annulus" / "sweep.py"]
    found = {str(p.relative_to(ROOT)): lines for p in face
             if (lines := _scene_key_tables(p, keys))}
    assert found == {}


def test_a_scene_key_table_is_found(tmp_path):
    """The rule above sees a literal table of scene keys."""
    source = tmp_path / "flags.py"
    source.write_text('FLAGS = {"w": float, "t": (float, "m"), "nu": 0.5, "other": 1}\n'
                      'RECORD = {"w": s.w, "t": s.t, "nu": s.nu}\n')
    assert _scene_key_tables(source, {"w", "t", "nu"}) == [1]
