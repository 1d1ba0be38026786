"""The package's import graph, imports inside functions counted: no import cycle.

Issue 25 found five cycles (the largest of 11 modules); all are gone, and a new one fails
here. Imports of the package's own modules inside functions stay within a small budget."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "python"

def _modules() -> dict[str, Path]:
    out = {}
    for p in ROOT.rglob("*.py"):
        parts = p.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = p
    return out


def _targets(node: ast.AST, module: str, mods: dict[str, Path]) -> set[str]:
    """The package modules an import statement in ``module`` loads (a ``from P import m``
    of a submodule m is an edge to P.m, not to the package P)."""
    if isinstance(node, ast.Import):
        return {a.name for a in node.names if a.name in mods}
    assert isinstance(node, ast.ImportFrom)
    base = node.module or ""
    if node.level:
        package = module.split(".")
        if mods[module].name != "__init__.py":
            package = package[:-1]
        package = package[: len(package) - node.level + 1]
        base = ".".join(package + ([node.module] if node.module else []))
    names = [a.name for a in node.names if a.name != "_core"]  # the extension: a leaf
    subs = {f"{base}.{n}" for n in names if f"{base}.{n}" in mods}
    return subs | ({base} if len(subs) < len(names) and base in mods else set())


def _cycles() -> list[set[str]]:
    mods = _modules()
    graph = {m: set() for m in mods}
    for m, path in mods.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                graph[m] |= _targets(node, m, mods) - {m}
    # strongly connected components (Tarjan, iterative enough for this package's depth)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[set[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(comp)

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle():
    assert _cycles() == [], "import cycles: " + "; ".join(str(sorted(c)) for c in _cycles())


def test_the_detector_finds_a_cycle(tmp_path, monkeypatch):
    pkg = tmp_path / "varistiff"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from varistiff import b\n")
    (pkg / "b.py").write_text("from varistiff.a import f\n")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    assert _cycles() == [{"varistiff.a", "varistiff.b"}]


#: Imports of the package's own modules inside functions (issue 25): what remains is for
#: optional heavy dependencies (gymnasium, SciPy/pandas kept out of the CLI's start).
#: May only shrink.
INNER_IMPORT_BUDGET = 4


def _inner_own_imports(root: Path) -> list[str]:
    """``file:line`` of each import of varistiff's own modules nested in a function."""
    out = set()
    for p in sorted((root / "varistiff").rglob("*.py")):
        for f in ast.walk(ast.parse(p.read_text())):
            if not isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for n in ast.walk(f):
                own = (isinstance(n, ast.ImportFrom) and (
                    n.level > 0 or (n.module or "").startswith("varistiff"))) or (
                    isinstance(n, ast.Import) and any(
                        a.name.split(".")[0] == "varistiff" for a in n.names))
                if own:
                    out.add(f"{p.relative_to(root)}:{n.lineno}")
    return sorted(out)


def test_inner_imports_of_own_modules_stay_within_the_budget():
    found = _inner_own_imports(ROOT)
    assert len(found) <= INNER_IMPORT_BUDGET, (
        f"{len(found)} imports of varistiff modules inside functions (budget "
        f"{INNER_IMPORT_BUDGET}); move them to module top:\n" + "\n".join(found)
    )


def test_the_inner_import_count_sees_nested_imports(tmp_path):
    pkg = tmp_path / "varistiff"
    pkg.mkdir()
    (pkg / "a.py").write_text(
        "import varistiff.b\n\ndef f():\n    from . import b\n    import varistiff.c\n"
        "    def g():\n        from varistiff.b import x\n    import numpy\n"
    )
    assert _inner_own_imports(tmp_path) == ["varistiff/a.py:4", "varistiff/a.py:5",
                                            "varistiff/a.py:7"]
