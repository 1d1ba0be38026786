"""Outcomes of the static diagrams (Figs. 8, 9, 11) with their checked claims."""

from __future__ import annotations

from varistiff.model.joints import joint
from varistiff.paper.diagrams import (
    deflection_torque_figure,
    diagram_metrics,
    torque_stiffness_figure,
)
from varistiff.paper.report import Claim
from varistiff.paper.scenarios import Outcome

TAU_D = 20.0  # N m: the torque at which the feasible stiffness band is shown (Fig. 11)


def fig8_9() -> list[Outcome]:
    """Figs. 8 and 9: VS-Joint torque/stiffness and deflection/torque over sigma."""
    j = joint("vs_joint")
    m = diagram_metrics(j, TAU_D)
    f8 = Outcome("fig8", metrics=m)
    f8.figures["fig8_vs_joint_torque_stiffness"] = torque_stiffness_figure(
        j, "VS-Joint: torque/stiffness over the preset sigma", tau_d=TAU_D
    )
    f8.claims.append(
        Claim(
            "fig8",
            "progressive torque/deflection characteristic (stiffness grows with load)",
            f"k_phi monotone in |phi| at 100 %: {bool(m['progressive'])}; "
            f"k_phi(phi_max)/k_phi(0) = {m['k_phi_ratio_over_deflection_stiffest']:.2f}",
            bool(m["progressive"]) and m["k_phi_ratio_over_deflection_stiffest"] > 2.0,
        )
    )
    f8.claims.append(
        Claim(
            "fig8",
            "the diagram gives the preset for a desired stiffness at a nominal torque",
            f"feasible k_phi at {TAU_D:g} N m: [{m['feasible_k_min_at_tau_d']:.0f}, "
            f"{m['feasible_k_max_at_tau_d']:.0f}] N m/rad",
            m["feasible_k_max_at_tau_d"] > 1.2 * m["feasible_k_min_at_tau_d"],
        )
    )
    f9 = Outcome("fig9", metrics={"tau_d": TAU_D})
    f9.figures["fig9_vs_joint_deflection_torque"] = deflection_torque_figure(
        j, "VS-Joint: deflection/torque over the preset sigma"
    )
    return [f8, f9]


def fig11() -> Outcome:
    """Fig. 11: QA-Joint torque/stiffness with the feasible stiffness range at tau_d."""
    j = joint("qa_joint")
    m = diagram_metrics(j, TAU_D)
    b = j.element.params()["b"]
    out = Outcome("fig11", metrics=m)
    out.figures["fig11_qa_joint_torque_stiffness"] = torque_stiffness_figure(
        j, "QA-Joint: torque/stiffness, feasible stiffness at $\\tau_d$", tau_d=TAU_D
    )
    out.claims.append(
        Claim(
            "fig11",
            "a limited mechanical stiffness range is available at a given torque",
            f"at {TAU_D:g} N m: [{m['feasible_k_min_at_tau_d']:.0f}, "
            f"{m['feasible_k_max_at_tau_d']:.0f}] N m/rad; lower bound above b|tau| = "
            f"{b * TAU_D:.0f}",
            m["feasible_k_min_at_tau_d"] > b * TAU_D
            and m["feasible_k_max_at_tau_d"] > m["feasible_k_min_at_tau_d"],
        )
    )
    return out
