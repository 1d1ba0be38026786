"""Matplotlib figures of results, in the layout of the paper's Figs. 12-14."""

from __future__ import annotations

from typing import Any


def _mpl():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        try:
            import matplotlib.pyplot as plt  # noqa: F401
        except Exception:  # pragma: no cover - headless fallback
            matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def style_axes(axes, legend: bool = True) -> None:
    """The figures' common look: a light grid on every axis of ``axes`` and, with
    ``legend``, a small legend."""
    for a in axes:
        a.grid(True, alpha=0.3)
        if legend:
            a.legend(fontsize="x-small")


def finish_stacked(fig, axes, ylabels, title: str, title_size: str | None = None) -> None:
    """Finishes a figure of panels stacked over one time axis: the y label of each panel of
    ``axes`` from ``ylabels``, "time (s)" under the last, :func:`style_axes`, ``title``
    over the first (``title_size``: its font size) and the layout tightened."""
    for a, label in zip(axes, ylabels, strict=True):
        a.set_ylabel(label)
    axes[-1].set_xlabel("time (s)")
    style_axes(axes)
    axes[0].set_title(title, **({} if title_size is None else {"fontsize": title_size}))
    fig.tight_layout()


def plot_result(result: Any, title: str | None = None, axes=None):
    """Four panels: (a) motor and link position, (b) velocities, (c) spring torque,
    (d) stiffness. Returns the matplotlib Figure."""
    plt = _mpl()
    if axes is None:
        fig, axes = plt.subplots(4, 1, figsize=(6.4, 8.0), sharex=True)
    else:
        fig = axes[0].figure
    t = result["t"]
    ax = axes[0]
    ax.plot(t, result["theta"], label=r"motor $\theta$")
    ax.plot(t, result["q"], label="link $q$")
    ax.plot(t, result["q_d"], "k--", lw=0.8, label="desired $q_d$")
    ax.set_ylabel("position (rad)")
    ax.legend(loc="best", fontsize="small")
    ax = axes[1]
    ax.plot(t, result["dtheta"], label=r"motor $\dot\theta$")
    ax.plot(t, result["dq"], label=r"link $\dot q$")
    ax.set_ylabel("velocity (rad/s)")
    ax.legend(loc="best", fontsize="small")
    ax = axes[2]
    ax.plot(t, result["tau"], label=r"spring $\tau$")
    ax.set_ylabel("torque (N m)")
    ax.legend(loc="best", fontsize="small")
    ax = axes[3]
    ax.plot(t, result["k_phi"], label=r"$k_\phi$")
    ax.set_ylabel("stiffness (N m/rad)")
    ax.set_xlabel("time (s)")
    ax.legend(loc="best", fontsize="small")
    for a in axes:
        a.grid(True, alpha=0.3)
    if title:
        axes[0].set_title(title)
    fig.tight_layout()
    return fig


def save(fig, path_without_suffix: str) -> list[str]:
    """Saves a figure as PNG and SVG; returns the paths written."""
    paths = []
    for suffix in (".png", ".svg"):
        p = f"{path_without_suffix}{suffix}"
        fig.savefig(p, dpi=130)
        paths.append(p)
    _mpl().close(fig)
    return paths
