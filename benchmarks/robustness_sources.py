"""What each error source of the robustness study costs (issue 14; docs/robustness.md).

Turns on one error source at a time (``varistiff.studies.robustness.SOURCES``), then none and all,
at presets 0.1, 0.5 and 1.0, for the scheduled state feedback in both designs ("paper" and
the default "robust") and the fixed-gain baseline (gains designed once at the stiffest
preset), and writes the residual-RMS table between the markers of docs/robustness.md:

    python benchmarks/robustness_sources.py [--cases 40] [--seed 0] [--doc docs/robustness.md]

A cell is the residual RMS median (rad) over the cases; a "*" marks a controller that settled
in fewer than 99 % of them (the settled fraction follows).
"""

from __future__ import annotations

import argparse
from pathlib import Path

BEGIN, END = "<!-- sources:begin -->", "<!-- sources:end -->"
PRESETS = (0.1, 0.5, 1.0)
JOINTS = ("vs_joint", "qa_joint")
CONTROLLERS = {
    "paper": {"kind": "state-feedback", "design": "paper"},
    "robust": {"kind": "state-feedback", "design": "robust"},
    "fixed": "fixed-gain",
}
ROWS = ("none",) + (
    "coulomb",
    "friction",
    "quantisation",
    "noise",
    "delay",
    "inertia",
    "stiffness",
    "saturation",
) + ("all",)


def measure(joint: str, preset: float, row: str, n_cases: int, seed: int) -> dict:
    """The study of one table cell group: ``row`` is a source name, "none" or "all"."""
    from varistiff.studies.robustness import study

    sources = None if row == "all" else ([] if row == "none" else [row])
    return study(
        joint,
        n_cases,
        seed,
        preset=preset,
        sources=sources,
        controllers=CONTROLLERS,
        progress=False,
    )["controllers"]


def _cell(v: dict) -> str:
    s = f"{v['residual_rms_median']:.1e}"
    if v["settled_fraction"] < 0.99:
        s += f" *{v['settled_fraction']:.0%}"
    return s


def table(n_cases: int, seed: int, joints=JOINTS, presets=PRESETS, rows=ROWS) -> str:
    """The markdown tables (one per joint), as written into the doc."""
    out = [
        f"Residual RMS median (rad), {n_cases} cases per cell, seed {seed}; "
        "paper / robust / fixed-gain; `*NN%`: settled in fewer than 99 % of the cases.",
        "",
    ]
    for joint in joints:
        head = "| source | " + " | ".join(f"preset {p}" for p in presets) + " |"
        out += [f"**{joint}**", "", head, "|---" * (len(presets) + 1) + "|"]
        for row in rows:
            cells = []
            for p in presets:
                c = measure(joint, p, row, n_cases, seed)
                cells.append(" / ".join(_cell(c[k]) for k in CONTROLLERS))
            out.append(f"| {row} | " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def write(doc: Path, text: str) -> None:
    """Replaces the text between the markers of ``doc`` with ``text``."""
    src = doc.read_text()
    a, b = src.index(BEGIN) + len(BEGIN), src.index(END)
    doc.write_text(src[:a] + "\n" + text + src[b:])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=int, default=40)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--doc", type=Path, default=Path(__file__).parent.parent / "docs/robustness.md")
    p.add_argument("--joints", nargs="+", default=list(JOINTS))
    p.add_argument("--presets", nargs="+", type=float, default=list(PRESETS))
    p.add_argument("--rows", nargs="+", default=list(ROWS))
    a = p.parse_args(argv)
    write(a.doc, table(a.cases, a.seed, a.joints, a.presets, a.rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
