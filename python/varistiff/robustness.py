"""Monte-Carlo robustness study of the controllers under model errors (docs/robustness.md).

Each case draws, with a seeded generator: plant inertias J_theta, J_q scaled by U(0.7, 1.3),
the stiffness map scaled by U(0.7, 1.3), viscous and Coulomb friction on motor and link and
intrinsic spring damping, Gaussian sensor noise and encoder quantisation, one control step of
delay and a motor torque limit; the controller keeps the nominal model. The scenario is the
paper's settle-then-step (Figs. 12-14). All cases run in parallel on all cores.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.ma  # noqa: F401 (nanmedian loads it lazily: here, so a Ctrl-C summary is quick)

from varistiff.elements import ElasticElement
from varistiff.joints import Joint
from varistiff.joints import joint as builtin_joint
from varistiff.scenario import Dissipation, InitialState, SensorNoise, Step
from varistiff.simulation import ControllerSpec, simulate_batch

CONTROLLERS = {"state-feedback": "state-feedback", "pd": "pd", "fixed-gain": "fixed-gain"}
STEP_SIZE, STEP_T0, STEP_DURATION, DURATION = 0.3, 1.5, 1.0, 5.0
PRESET = 0.5
# The study (and its table in docs/robustness.md) runs on the reduced model (6)-(7), the
# paper's design model; the library's default is the full model (4).
MODEL = "reduced"
ENCODER_COUNTS = 2**18  # per revolution: quantisation step 2 pi / 2^18 rad


def scaled_element(el: ElasticElement, factor: float) -> ElasticElement:
    """The element with its torque (and stiffness) map scaled by ``factor`` (> 0)."""
    p = el.params()
    lo, hi = el.sigma_range
    kind = el.kind
    if kind == "cam_roller" and p["profile"] == "circular_groove":
        return ElasticElement.cam_roller_circular(
            factor * p["k"], p["rho"], p["radius"], lo, hi, el.phi_limit(lo)
        )
    if kind == "cam_roller" and p["profile"] == "polynomial":
        return ElasticElement.cam_roller_polynomial(
            factor * p["k"], tuple(p["coeffs"]), lo, hi, el.phi_limit(lo)
        )
    if kind == "cam_roller" and p["profile"] == "spline":
        return ElasticElement.cam_roller_spline(
            factor * p["k"], p["phi_samples"], p["f_samples"], lo, hi, el.phi_limit(lo)
        )
    if kind == "quasi_antagonistic":
        return ElasticElement.quasi_antagonistic(factor * p["a"], p["b"], lo, hi, el.phi_limit(lo))
    if kind == "linear":
        return ElasticElement.linear(factor * p["k"], el.phi_max)
    if kind == "sinh_antagonistic":
        return ElasticElement.sinh_antagonistic(factor * p["k"], p["a"], hi, p["deflection_limit"])
    if kind == "bavs":
        return ElasticElement.bavs(
            factor * p["ka"], factor * p["kb"], p["ke"], hi, p["deflection_limit"]
        )
    raise ValueError(f"scaling of element kind {kind!r} is not supported")


@dataclass(frozen=True)
class Case:
    """One drawn set of model errors."""

    inertia_factor_theta: float
    inertia_factor_q: float
    stiffness_factor: float
    dissipation: Dissipation
    noise: SensorNoise
    delay_steps: int
    tau_max: float


def draw_cases(n: int, seed: int) -> list[Case]:
    """``n`` reproducible cases from ``seed``."""
    rng = np.random.default_rng(seed)
    quant = 2 * np.pi / ENCODER_COUNTS
    out = []
    for i in range(n):
        out.append(
            Case(
                inertia_factor_theta=float(rng.uniform(0.7, 1.3)),
                inertia_factor_q=float(rng.uniform(0.7, 1.3)),
                stiffness_factor=float(rng.uniform(0.7, 1.3)),
                dissipation=Dissipation(
                    d_phi=float(rng.uniform(0.0, 0.2)),
                    b_theta=float(rng.uniform(0.0, 1.0)),
                    fc_theta=float(rng.uniform(0.0, 0.5)),
                    b_q=float(rng.uniform(0.0, 0.2)),
                    fc_q=float(rng.uniform(0.0, 0.2)),
                    v_s=1e-2,
                ),
                noise=SensorNoise(
                    theta_std=1e-5,
                    q_std=1e-5,
                    dtheta_std=1e-3,
                    dq_std=1e-3,
                    theta_quant=quant,
                    q_quant=quant,
                    seed=seed * 100003 + i,
                ),
                delay_steps=1,
                tau_max=float(rng.uniform(30.0, 60.0)),
            )
        )
    return out


def _plant(nominal: Joint, c: Case) -> Joint:
    i = nominal.inertias
    return Joint(
        scaled_element(nominal.element, c.stiffness_factor),
        j_theta=i["J_theta"] * c.inertia_factor_theta,
        j_q=i["J_q"] * c.inertia_factor_q,
        j_c=i["J_c"],
        j_r=i["J_r"],
        j_sigma=i["J_sigma"],
        gear_ratio=i["gear_ratio"],
        tau_theta_max=c.tau_max,
        name=f"{nominal.name}-perturbed",
    )


def _metrics(r) -> dict[str, float]:
    t, q, q_d = r["t"], r["q"], r["q_d"]
    if r.n_samples == 0:
        return {"stable": False, "settling_time": float("nan"), "residual_rms": float("nan")}
    t_end = STEP_T0 + STEP_DURATION
    last = t > t[-1] - 1.0
    err = q - q_d
    stable = bool(
        r.completed
        and np.all(np.isfinite(err))
        and t[-1] >= DURATION - 1e-9
        and np.max(np.abs(err[last])) < 0.5 * STEP_SIZE
    )
    tol = 0.02 * STEP_SIZE
    after = t >= t_end
    outside = np.nonzero(np.abs(err[after]) > tol)[0]
    if not stable:
        ts = float("nan")
    elif len(outside) == 0:
        ts = 0.0
    elif outside[-1] == np.count_nonzero(after) - 1:
        ts = float("nan")
    else:
        ts = float(t[after][outside[-1] + 1] - t_end)
    return {
        "stable": stable,
        "settling_time": ts,
        "residual_rms": float(np.sqrt(np.mean((err[last] - np.mean(err[last])) ** 2))),
    }


SEED_MAX = 2**32 - 1


def _check_study_args(n_cases: Any, seed: Any) -> None:
    from varistiff.errors import ParameterError

    for name, v, hi in (("n_cases", n_cases, 100_000), ("seed", seed, SEED_MAX)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 0 <= v <= hi:
            raise ParameterError(
                f"{name} = {v!r} must be an integer in [0, {hi}]", name, None, 0.0, float(hi)
            )


def study(
    joint_name: str,
    n_cases: int,
    seed: int = 0,
    *,
    control: Any = None,
    progress: bool | None = None,
) -> dict[str, Any]:
    """Runs the study; returns per controller stable_fraction, settling_time_median,
    residual_rms_median (and the per-case values). n_cases in [0, 100000], seed in
    [0, 2^32 - 1]. Ctrl-C (or ``control.cancel()``) raises :class:`SimulationInterrupted`
    whose ``result`` is the study over the cases that finished (``"partial": True``)."""
    from varistiff.errors import SimulationInterrupted

    _check_study_args(n_cases, seed)
    nominal = builtin_joint(joint_name)
    cases = draw_cases(n_cases, seed)
    sigma = nominal.element.sigma_from_fraction(PRESET)
    phi0 = 0.5 * nominal.element.phi_limit(sigma)
    batch = []
    for ctrl in CONTROLLERS:
        for c in cases:
            batch.append(
                dict(
                    joint=_plant(nominal, c),
                    controller_joint=nominal,
                    controller=ControllerSpec(kind=ctrl, extra={"delay_steps": c.delay_steps}),
                    sigma=sigma,
                    reference=Step(0.0, STEP_SIZE, STEP_T0, STEP_DURATION),
                    duration=DURATION,
                    initial=InitialState(theta=phi0),
                    dissipation=c.dissipation,
                    noise=c.noise,
                    model=MODEL,
                )
            )
    head = {"joint": joint_name, "cases": n_cases, "seed": seed, "preset": PRESET}
    try:
        results = simulate_batch(
            batch, control=control, progress=progress
        )
    except SimulationInterrupted as exc:
        partial = _summary(head, exc.result, n_cases, partial=True)
        raise SimulationInterrupted(
            f"robustness study interrupted: {str(exc)}", partial
        ) from None
    return _summary(head, results, n_cases)


def _summary(
    head: dict[str, Any], results: list, n_cases: int, partial: bool = False
) -> dict[str, Any]:
    """Per-controller statistics over the finished runs (all of them unless ``partial``)."""
    out: dict[str, Any] = {**head, "controllers": {}}
    if partial:
        out["partial"] = True
    for k, ctrl in enumerate(CONTROLLERS):
        runs = results[k * n_cases : (k + 1) * n_cases]
        runs = [r for r in runs if not r.params.get("interrupted")]
        n = len(runs)
        ms = [_metrics(r) for r in runs]
        ts = np.array([m["settling_time"] for m in ms])
        rr = np.array([m["residual_rms"] for m in ms])
        stable = np.array([m["stable"] for m in ms])
        out["controllers"][ctrl] = {
            "stable_fraction": float(np.mean(stable)) if n else float("nan"),
            "settling_time_median": float(np.nanmedian(ts))
            if np.any(np.isfinite(ts))
            else float("nan"),
            "settled_fraction": float(np.mean(np.isfinite(ts))) if n else float("nan"),
            "residual_rms_median": float(np.nanmedian(rr))
            if np.any(np.isfinite(rr))
            else float("nan"),
            "settling_times": ts.tolist(),
            "residual_rms": rr.tolist(),
        }
        if partial:
            out["controllers"][ctrl]["cases_finished"] = n
    return out
