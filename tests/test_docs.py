"""The documentation: every public Python name has a docstring, and the site builds in
strict mode (warnings are errors: broken links and
anchors, docstrings griffe cannot parse, a tutorial cell that raises), with the tutorials
executed during the build."""

from __future__ import annotations

import ast
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "python" / "varistiff"


def _api_pages():
    path = ROOT / "scripts" / "docs_api_pages.py"
    spec = importlib.util.spec_from_file_location("docs_api_pages", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _undocumented(path: Path) -> list[str]:
    """Public classes, functions and methods of one module without a docstring (and the
    module itself)."""
    tree = ast.parse(path.read_text())
    missing = [] if ast.get_docstring(tree) else ["<module>"]

    def walk(body, prefix: str) -> None:
        for node in body:
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                if node.name.startswith("_"):
                    continue
                if not ast.get_docstring(node):
                    missing.append(prefix + node.name)
                if isinstance(node, ast.ClassDef):
                    walk(node.body, f"{prefix}{node.name}.")

    walk(tree.body, "")
    return missing


def test_every_public_name_has_a_docstring():
    gen = _api_pages()
    missing = []
    for mod in gen.public_modules():
        rel = Path(*mod.split("."))
        path = PACKAGE.parent / rel.with_suffix(".py")
        if not path.is_file():
            path = PACKAGE.parent / rel / "__init__.py"
        missing += [f"{mod}: {name}" for name in _undocumented(path)]
    assert not missing, "public names without a docstring:\n" + "\n".join(missing)


@pytest.mark.slow
def test_docs_site_builds_strictly_with_executed_tutorials(tmp_path):
    site = tmp_path / "site"
    # nbconvert's templates live in the base interpreter's share/jupyter: a venv made with
    # --system-site-packages does not look there by itself
    base = os.path.join(sys.base_prefix, "share", "jupyter")
    jupyter_path = os.pathsep.join(p for p in (os.environ.get("JUPYTER_PATH"), base) if p)
    env = {**os.environ, "MPLBACKEND": "Agg", "NO_MKDOCS_2_WARNING": "1",
           "JUPYTER_PATH": jupyter_path}
    p = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert p.returncode == 0, p.stdout[-4000:] + p.stderr[-4000:]
    # the tutorials ran: their printed results are on the pages
    quick = (site / "tutorials" / "quickstart" / "index.html").read_text()
    assert "final link angle q (rad): 0.4999" in quick
    paper = (site / "tutorials" / "paper_in_ten_minutes" / "index.html").read_text()
    assert "reproduced | state feedback dissipates the impact energy faster" in paper
    ident = (site / "tutorials" / "identification" / "index.html").read_text()
    assert "element: cam_roller" in ident
    arm = (site / "tutorials" / "arm" / "index.html").read_text()
    assert "total stiffness: completed True" in arm
    mj = (site / "tutorials" / "mujoco_contact" / "index.html").read_text()
    assert "impulse over 0.3 s 1.74 N s" in mj
    # the reference was generated from the docstrings
    ref = (site / "reference" / "varistiff.sim.joint" / "index.html").read_text()
    assert "simulate_batch" in ref and "Runs many simulations in parallel" in ref
    # one reference page per public module
    for mod in _api_pages().public_modules():
        assert (site / "reference" / mod / "index.html").is_file(), mod
