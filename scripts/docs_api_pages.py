"""The API reference pages of the docs site, generated at build time (an mkdocs hook, see
``hooks`` in ``mkdocs.yml``): one page ``reference/<module>.md`` per public module of
``python/varistiff`` (mkdocstrings renders it from the docstrings), and an index. A new
module appears in the reference by itself; nothing is committed under ``docs/reference``.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "python" / "varistiff"


def public_modules() -> list[str]:
    """Dotted names of the public modules: no path part starts with an underscore (except
    ``__init__``, which stands for its package). The compiled ``varistiff._core`` is private:
    its public names are documented where the Python API re-exports them."""
    names = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        elif parts[-1] == "__main__":
            continue
        if any(p.startswith("_") for p in parts):
            continue
        names.append(".".join(parts))
    return sorted(names)


def pages() -> dict[str, str]:
    """File name (under ``docs/reference/``) -> contents."""
    out = {}
    mods = public_modules()
    index = [
        "# API reference",
        "",
        "Generated from the docstrings by mkdocstrings (`scripts/docs_api_pages.py`). Units are",
        "SI (radians, N m, N m/rad, kg m^2, seconds); each parameter's docstring gives its",
        "unit and valid range. The top-level `varistiff` package re-exports the names most",
        "programs need (`vs.joint`, `vs.simulate`, ...).",
        "",
    ]
    for mod in mods:
        fname = f"{mod}.md"
        # the top-level package only re-exports: its names are documented in their modules
        opts = "\n    options:\n      members: false\n" if mod == "varistiff" else "\n"
        out[fname] = f"# `{mod}`\n\n::: {mod}{opts}"
        index.append(f"- [`{mod}`]({fname})")
    out["index.md"] = "\n".join(index) + "\n"
    return out


def on_files(files, config):
    """mkdocs hook: adds the generated pages to the site's files (before the nav is built)."""
    from mkdocs.structure.files import File

    for name, text in pages().items():
        files.append(File.generated(config, f"reference/{name}", content=text))
    return files
