"""The package layout's import rules (DEVELOPERS.md, issue 13 section 5), checked by parsing.

- ``model`` imports neither scikit-fem nor ``annulus``;
- ``validation`` is imported only by the command-line layer (``annulus.cli``, ``annulus.bench``
  and ``annulus.figures``), and never imports it;
- the engine imports nothing from the solvers, scenes, observables or command line; the
  solvers nothing from scenes, observables or the command line.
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
    assert importers and importers <= set(COMMAND_LINE)


def test_relative_imports_are_resolved():
    """``from .forms import`` counts as ``annulus.engine.forms``: no relative import slips by."""
    fake = ROOT / "annulus" / "engine" / "fvk.py"
    assert "annulus.engine.forms" in _imports(fake)
    assert "annulus.engine.linalg.factorize" in _imports(fake)
