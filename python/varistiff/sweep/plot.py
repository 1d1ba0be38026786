"""DIR/summary.png: the study's metric against one swept field (a line, the mean over the
other fields' values with its min-max band) or two (a heat map of the mean)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from varistiff.results.plots import _mpl
from varistiff.sweep.study import Study


def _numeric(col) -> bool:
    return np.issubdtype(np.asarray(col).dtype, np.number)


def summary_plot(study: Study, table, path: str | Path) -> Path | None:
    """Writes the summary plot of ``table`` (cases.parquet) to ``path``; None when no
    swept field is a number or a category (nothing to plot against)."""
    df = table.to_pandas() if hasattr(table, "to_pandas") else table
    metric = study.metric
    axes_fields = [p for p, _ in study.grid] or [d.path for d in study.draws_spec]
    if study.kind == "robustness":
        axes_fields = ["controller"]
    axes_fields = [p for p in axes_fields if p in df and df[p].map(np.isscalar).all()]
    if not axes_fields or df.empty:
        return None
    plt = _mpl()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    title = f"{study.name}: {metric} ({len(df)} cases)"
    if len(axes_fields) >= 2 and study.grid:
        x, y = axes_fields[:2]
        grid = df.pivot_table(index=y, columns=x, values=metric, aggfunc="mean", dropna=False)
        im = ax.imshow(grid.to_numpy(dtype=float), origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(len(grid.columns)), [f"{v:g}" if _num(v) else v for v in grid.columns])
        ax.set_yticks(range(len(grid.index)), [f"{v:g}" if _num(v) else v for v in grid.index])
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        fig.colorbar(im, ax=ax, label=f"{metric} (mean)")
    else:
        x = axes_fields[0]
        g = df.groupby(x, sort=True)[metric]
        mean, lo, hi = g.mean(), g.min(), g.max()
        keys = list(mean.index)
        pos = np.asarray(keys, dtype=float) if _numeric(df[x]) else np.arange(len(keys))
        if study.grid or study.kind == "robustness":
            ax.plot(pos, mean.to_numpy(), "o-", label="mean")
            ax.fill_between(pos, lo.to_numpy(), hi.to_numpy(), alpha=0.25, label="min-max")
            ax.legend()
        else:  # random draws only: every case
            ax.plot(df[x], df[metric], ".", alpha=0.6)
        if not _numeric(df[x]):
            ax.set_xticks(pos, keys)
        ax.set_xlabel(x)
        ax.set_ylabel(metric)
    ax.set_title(title)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _num(v) -> bool:
    return isinstance(v, (int, float, np.number)) and not isinstance(v, bool)
