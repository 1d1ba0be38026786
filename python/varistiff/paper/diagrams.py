"""The paper's static diagrams: Fig. 8 (VS-Joint torque/stiffness over the preset sigma),
Fig. 9 (VS-Joint deflection/torque over sigma) and Fig. 11 (QA-Joint torque/stiffness with
the feasible stiffness range at a torque tau_d)."""

from __future__ import annotations

from typing import Any

import numpy as np

from varistiff.model.joints import Joint
from varistiff.model.presets import stiffness_range
from varistiff.results.plots import _mpl


def preset_curves(joint: Joint, n_sigma: int = 6, n_phi: int = 201) -> list[dict[str, Any]]:
    """For ``n_sigma`` presets evenly spread over the sigma range, the curves phi -> (tau,
    k_phi) over the deflection range. Each entry: sigma, fraction (1 = stiffest), phi, tau,
    k_phi arrays."""
    el = joint.element
    out = []
    for frac in np.linspace(0.0, 1.0, n_sigma):
        sigma = el.sigma_from_fraction(float(frac))
        m = el.phi_limit(sigma)
        phi = np.linspace(-m, m, n_phi)
        e = el.evaluate(phi, sigma)
        out.append(
            {
                "sigma": sigma,
                "fraction": float(frac),
                "phi": phi,
                "tau": e["tau"],
                "k_phi": e["k_phi"],
            }
        )
    return out


def _preset_figure(joint: Joint, signal: str):
    """A figure with one curve of ``signal`` (``"k_phi"`` or ``"phi"``) over the joint
    torque per preset of :func:`preset_curves`."""
    plt = _mpl()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    unit = "m" if joint.element.kind == "cam_roller" else "rad"
    for c in preset_curves(joint):
        ax.plot(
            c["tau"],
            c[signal],
            label=f"$\\sigma$ = {c['sigma']:.4g} {unit} ({100 * c['fraction']:.0f} %)",
        )
    return fig, ax


def _finish(fig, ax, ylabel: str, title: str):
    ax.set_xlabel(r"joint torque $\tau$ (N m)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", loc="best")
    fig.tight_layout()
    return fig


def torque_stiffness_figure(joint: Joint, title: str, tau_d: float | None = None):
    """Torque/stiffness diagram parameterised over sigma (Figs. 8 and 11). With ``tau_d``,
    the feasible stiffness interval at that torque is marked (Fig. 11)."""
    fig, ax = _preset_figure(joint, "k_phi")
    if tau_d is not None:
        k_lo, k_hi = stiffness_range(joint, tau_d)
        ax.plot(
            [tau_d, tau_d],
            [k_lo, k_hi],
            "k-",
            lw=3,
            alpha=0.6,
            label=f"feasible $k_\\phi$ at $\\tau_d$ = {tau_d:g} N m",
        )
        ax.axvline(tau_d, color="k", ls=":", lw=0.8)
    return _finish(fig, ax, r"stiffness $k_\phi$ (N m/rad)", title)


def deflection_torque_figure(joint: Joint, title: str):
    """Deflection/torque diagram parameterised over sigma (Fig. 9)."""
    fig, ax = _preset_figure(joint, "phi")
    return _finish(fig, ax, r"deflection $\phi$ (rad)", title)


def diagram_metrics(joint: Joint, tau_d: float) -> dict[str, float]:
    """Numbers behind the static claims: stiffness variation over the deflection range at
    the stiffest preset, progressivity, and the feasible stiffness band at tau_d."""
    el = joint.element
    s = el.sigma_stiffest
    m = el.phi_limit(s)
    phi = np.linspace(0.0, m, 201)
    k = el.stiffness(phi, s)
    k_lo, k_hi = stiffness_range(joint, tau_d)
    return {
        "k_phi_at_zero_stiffest": float(k[0]),
        "k_phi_ratio_over_deflection_stiffest": float(np.max(k) / np.min(k)),
        "progressive": float(np.all(np.diff(k) >= -1e-9 * np.max(k))),
        "tau_d": float(tau_d),
        "feasible_k_min_at_tau_d": float(k_lo),
        "feasible_k_max_at_tau_d": float(k_hi),
    }
