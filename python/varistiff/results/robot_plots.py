"""Plots of a robot run (matplotlib)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from varistiff.results.decimate import envelope_indices


class _Decimated(dict):
    """The samples ``idx`` of a robot result, with its ``n`` and ``params``."""

    def __init__(self, result: Any, idx: Any) -> None:
        super().__init__({k: result[k][idx] for k in result})
        self.n, self.params = result.n, result.params


def plot_robot_result(result: Any, path: str | Path | None = None) -> Any:
    """Four panels: q_i with q_d,i; phi_i; tau_i; E_kin, E_pot, E_diss. Saves to ``path``
    (PNG, or SVG by suffix) when given; returns the figure."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    drawn = [f"{s}_{i}" for s in ("q", "q_d", "phi", "tau") for i in range(1, result.n + 1)]
    drawn += ["E_kin", "E_pot", "E_diss"]
    idx = envelope_indices([result[c] for c in drawn])  # long runs: min/max envelope
    if len(idx) < len(result["t"]):
        result = _Decimated(result, idx)
    t = result["t"]
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for i in range(1, result.n + 1):
        (line,) = axes[0].plot(t, result[f"q_{i}"], label=f"q_{i}")
        axes[0].plot(t, result[f"q_d_{i}"], "--", color=line.get_color(), lw=0.8)
        axes[1].plot(t, result[f"phi_{i}"], label=f"phi_{i}")
        axes[2].plot(t, result[f"tau_{i}"], label=f"tau_{i}")
    for name in ("E_kin", "E_pot", "E_diss"):
        axes[3].plot(t, result[name], label=name)
    for ax, label in zip(axes, ("q (rad)", "phi (rad)", "tau (N m)", "energy (J)"), strict=True):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=4, loc="best")
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(f"{result.params.get('robot', 'robot')}: {result.params.get('controller')}")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path)
    return fig
