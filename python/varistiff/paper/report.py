"""A self-contained HTML report: every figure embedded, each claim of the paper beside what
we measured, unreproduced claims shown as such."""

from __future__ import annotations

import base64
import html
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and its check on our metrics."""

    figure: str
    text: str
    measured: str
    reproduced: bool


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    mime = "image/gif" if path.suffix == ".gif" else "image/png"
    return f'<img alt="{html.escape(path.stem)}" src="data:{mime};base64,{data}"/>'


def write_report(
    out_dir: Path, figures: dict[str, list[str]], claims: list[Claim], summary: dict[str, Any]
) -> Path:
    """Writes ``report.html`` in ``out_dir`` and returns its path."""
    rows = []
    for c in claims:
        status = "reproduced" if c.reproduced else "NOT reproduced"
        cls = "ok" if c.reproduced else "no"
        rows.append(
            f"<tr class='{cls}'><td>{html.escape(c.figure)}</td><td>{html.escape(c.text)}</td>"
            f"<td>{html.escape(c.measured)}</td><td>{status}</td></tr>"
        )
    figs = []
    for name, paths in figures.items():
        png = next((Path(p) for p in paths if p.endswith((".png", ".gif"))), None)
        if png is not None and png.exists():
            figs.append(f"<figure>{_img(png)}<figcaption>{html.escape(name)}</figcaption></figure>")
    metric_rows = []
    for fig, metrics in summary.items():
        if not isinstance(metrics, dict):
            continue
        for key, val in metrics.items():
            if isinstance(val, (int, float)):
                metric_rows.append(
                    f"<tr><td>{html.escape(fig)}</td><td>{html.escape(key)}</td><td>{val:.4g}</td></tr>"
                )
    n_ok = sum(c.reproduced for c in claims)
    doc = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"/>
<title>varistiff: reproduction of Albu-Schaeffer et al.</title>
<style>
body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; }}
table {{ border-collapse: collapse; width: 100%; margin-bottom: 2em; }}
td, th {{ border: 1px solid #ccc; padding: 4px 8px; font-size: 0.9em; vertical-align: top; }}
tr.ok td:last-child {{ color: #070; font-weight: bold; }}
tr.no td:last-child {{ color: #b00; font-weight: bold; }}
figure {{ display: inline-block; width: 48%; margin: 0.5%; }}
figure img {{ width: 100%; }}
</style></head><body>
<h1>Reproduction of "Dynamic Modelling and Control of Variable Stiffness Actuators"</h1>
<p>{n_ok} of {len(claims)} claims reproduced. Parameter sets are representative (the DLR
tables are not public); see docs/parameters.md. Figs. 15-17 are the paper's experiments: they
run on a simulated test bed (encoders, noise, one step of delay, friction, model mismatch;
docs/reproduce.md), the claims marked "(test bed)" are checked there, and the plots show the
test bed solid beside the ideal simulation dashed.</p>
<h2>Claims</h2>
<table><tr><th>figure</th><th>claim of the paper</th><th>measured</th><th>status</th></tr>
{"".join(rows)}</table>
<h2>Figures</h2>
{"".join(figs)}
<h2>Metrics</h2>
<table><tr><th>figure</th><th>metric</th><th>value</th></tr>{"".join(metric_rows)}</table>
</body></html>
"""
    path = out_dir / "report.html"
    path.write_text(doc, encoding="utf-8")
    return path
