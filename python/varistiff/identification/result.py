"""The result of :func:`varistiff.identification`: parameters, uncertainty, report, plots."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from varistiff.model.elements import ElasticElement
from varistiff.model.joints import Joint, builtin_joints, joint
from varistiff.model.scenario import Dissipation

from .torque_estimate import tau_hat


def inertias_from_kind(kind: str) -> str:
    """The built-in joint whose inertias a joint file of element kind ``kind`` borrows
    (static torque data do not determine inertias): the first built-in joint of that kind."""
    return next(n for n in builtin_joints() if joint(n).element.kind == kind)


@dataclass
class IdentifyResult:
    """An identified element. ``params``/``stderr``: physical parameters (element's own
    names; cam roller: ``k`` and the lift ``f1..fn`` (m) at ``knots[1:]``; with friction:
    ``tau_f_phi`` (N m) and ``d_phi`` (N m s/rad)); ``correlation``: their correlation
    matrix; ``residuals`` = model - data (N m); ``rmse`` (N m); ``aic``, ``bic``."""

    kind: str
    element: ElasticElement
    params: dict[str, float]
    stderr: dict[str, float]
    correlation: pd.DataFrame
    residuals: np.ndarray
    rmse: float
    aic: float
    bic: float
    n_params: int
    data: pd.DataFrame
    friction: dict[str, float] | None = None
    knots: np.ndarray | None = None
    ranges: dict[str, float] = field(default_factory=dict)
    selection: pd.DataFrame | None = None
    notes: list[str] = field(default_factory=list)

    # Derived ---------------------------------------------------------------------------
    def dead_zone(self) -> dict[str, Any] | None:
        """The dead band friction causes in a torque estimate from the deflection: the
        estimate tau(phi) misses the friction torque, +-tau_f on reversal; in deflection
        the band is 2 tau_f / k_phi(0, sigma) wide (rad) at each measured sigma."""
        if self.friction is None:
            return None
        tf = self.friction["tau_f_phi"]
        sig = np.unique(self.data["sigma"].to_numpy())
        s_eval = np.zeros_like(sig) if self.kind == "linear" else sig
        k0 = self.element.stiffness(np.zeros_like(sig), s_eval)
        return {
            "torque_band": 2.0 * tf,
            "sigma": sig.tolist(),
            "deflection_band": (2.0 * tf / k0).tolist(),
        }

    def to_dict(self) -> dict[str, Any]:
        """The result as a JSON-able dict: element kind, parameters (SI), friction,
        fit statistics."""
        out: dict[str, Any] = {
            "element": self.kind,
            "params": self.params,
            "stderr": self.stderr,
            "correlation": self.correlation.to_numpy().tolist(),
            "rmse": self.rmse,
            "aic": self.aic,
            "bic": self.bic,
            "n_points": int(len(self.residuals)),
            "n_params": self.n_params,
            "ranges": self.ranges,
            "friction": self.friction,
            "dead_zone": self.dead_zone(),
            "notes": self.notes,
            "residuals": self.residuals.tolist(),
        }
        if self.knots is not None:
            out["knots"] = self.knots.tolist()
        if self.selection is not None:
            out["selection"] = self.selection.to_dict(orient="records")
        return out

    def report(self) -> str:
        """A plain-text report: parameters with standard errors, correlations, fit."""
        lines = [f"element        {self.kind}", f"points         {len(self.residuals)}"]
        lines.append(f"{'parameter':14s} {'value':>14s} {'std error':>12s} {'rel':>9s}")
        for k, v in self.params.items():
            se = self.stderr[k]
            rel = f"{100 * se / abs(v):8.3f}%" if abs(v) >= 0.01 * se and v != 0 else "      n/a"
            lines.append(f"{k:14s} {v:14.6g} {se:12.3g} {rel}")
        names = list(self.params)
        if len(names) > 1:
            lines.append("correlations")
            c = self.correlation.to_numpy()
            for i in range(len(names)):
                for j in range(i):
                    if abs(c[i, j]) > 0.9 or len(names) <= 4:
                        lines.append(f"  {names[j]} ~ {names[i]}: {c[i, j]:+.3f}")
        lines.append(f"RMSE           {self.rmse:.4g} N m")
        lines.append(f"max |residual| {np.max(np.abs(self.residuals)):.4g} N m")
        lines.append(f"AIC, BIC       {self.aic:.1f}, {self.bic:.1f}")
        dz = self.dead_zone()
        if dz is not None:
            bands = ", ".join(f"{b:.3g}" for b in dz["deflection_band"])
            lines.append(f"dead zone      torque +-{dz['torque_band'] / 2:.4g} N m; "
                         f"deflection band {bands} rad")
        if self.selection is not None:
            lines.append("model selection (smallest BIC wins)")
            for row in self.selection.itertuples():
                lines.append(f"  {row.kind:20s} p={row.n_params:2d} rmse={row.rmse:.4g} "
                             f"bic={row.bic:.1f}")
        lines.extend(self.notes)
        return "\n".join(lines)

    def tau_hat(self, phi: Any, sigma: Any) -> np.ndarray:
        """Torque from a measured deflection with the identified element (N m): the
        estimate that replaces a torque sensor (see ``torque_estimate.tau_hat``)."""
        return tau_hat(self.element, phi, sigma)

    # Joint files -----------------------------------------------------------------------
    def joint(self, inertias_from: Any = None, name: str | None = None):
        """A :class:`~varistiff.model.joints.Joint` with the identified element, the inertias of
        ``inertias_from`` (a Joint, a built-in name or a joint file; default: the built-in
        joint of the same kind) and the identified friction as its ``dissipation``."""
        src = inertias_from if inertias_from is not None else inertias_from_kind(self.kind)
        ref = joint(src) if isinstance(src, str) else src
        i = ref.inertias
        j = Joint(self.element, i["J_theta"], i["J_q"], i["J_c"], i["J_r"], i["J_sigma"],
                  i["gear_ratio"], i["tau_theta_max"], name=name or f"identified_{self.kind}")
        if self.friction is not None:
            j.dissipation = Dissipation(tau_f_phi=self.friction["tau_f_phi"],
                                        d_phi=self.friction["d_phi"],
                                        v_s=self.friction["v_s"])
        return j

    # Plots -----------------------------------------------------------------------------
    def plot(self, path: Any = None):
        """Data against the fit, residuals against phi and sigma, the hysteresis loop.
        Returns the matplotlib figure (and writes it when ``path`` is given)."""
        import matplotlib

        if path is not None:
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        d = self.data
        phi, sigma, tau = (d[c].to_numpy() for c in ("phi", "sigma", "tau"))
        fit = tau + self.residuals
        fig, ax = plt.subplots(2, 2, figsize=(10, 7.5))
        sc = ax[0, 0].scatter(phi, tau, c=sigma, s=6, cmap="viridis", label="data")
        order = np.lexsort((phi, sigma))
        for s in np.unique(sigma)[:12]:
            sel = order[sigma[order] == s]
            el_s = 0.0 if self.kind == "linear" else s
            pg = np.linspace(phi[sel].min(), phi[sel].max(), 200)
            ax[0, 0].plot(pg, self.element.torque(pg, el_s), "k-", lw=0.8)
        fig.colorbar(sc, ax=ax[0, 0], label="sigma")
        ax[0, 0].set(xlabel="phi (rad)", ylabel="tau (N m)", title=f"data and fit: {self.kind}")
        ax[0, 1].scatter(phi, self.residuals, s=4)
        ax[0, 1].set(xlabel="phi (rad)", ylabel="residual (N m)", title="residuals vs phi")
        ax[1, 0].scatter(sigma, self.residuals, s=4)
        ax[1, 0].set(xlabel="sigma", ylabel="residual (N m)", title="residuals vs sigma")
        s0 = np.unique(sigma)[len(np.unique(sigma)) // 2]
        sel = sigma == s0
        ax[1, 1].plot(phi[sel], tau[sel], ".", ms=3, label="measured")
        ax[1, 1].plot(phi[sel], fit[sel], "-", lw=0.8, label="fit (with friction)"
                      if self.friction else "fit")
        ax[1, 1].set(xlabel="phi (rad)", ylabel="tau (N m)",
                     title=f"hysteresis loop at sigma = {s0:.4g}")
        ax[1, 1].legend()
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig
