"""Monte-Carlo robustness study of the controllers under model errors (docs/robustness.md).

Each case draws, with a seeded generator: plant inertias J_theta, J_q scaled by U(0.7, 1.3),
the stiffness map scaled by U(0.7, 1.3), viscous and Coulomb friction on motor and link and
intrinsic spring damping, Gaussian sensor noise and encoder quantisation, one control step of
delay and a motor torque limit; the controller keeps the nominal model. The scenario is the
paper's settle-then-step (Figs. 12-14) or a hard impact on the link at rest (Fig. 17);
the preset is a parameter. Every error source can be switched on alone (``sources``), which
is how the per-source table of docs/robustness.md is made
(``benchmarks/robustness_sources.py``).

This module is the single joint's physics of the robustness study kind (how one case is
simulated and measured, :data:`PHYSICS`, registered in :mod:`varistiff.sweep.kinds`) and
its :func:`study`. The cases run through the sweep engine on the same code path as the
robot's (:mod:`varistiff.studies.robot_robustness`, :mod:`varistiff.sweep.robustness_kind`): in
this process on all cores by default, or on a Dask cluster.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.ma  # noqa: F401 (nanmedian loads it lazily: here, so a Ctrl-C summary is quick)

from varistiff.errors import SimulationInterrupted
from varistiff.files import joint_file
from varistiff.model.joints import Joint
from varistiff.model.joints import joint as resolve_joint
from varistiff.model.model_errors import (
    ENCODER_COUNTS,
    case_noise,
    check_sources,
    drawn_dissipation,
    perturbed_joint,
    restricted_dissipation,
    restricted_noise,
    scaled_element,
)
from varistiff.model.scenario import Dissipation, InitialState, Pulse, SensorNoise, Step
from varistiff.results import metrics as M
from varistiff.sim.joint import CONTROLLERS as JOINT_CONTROLLERS
from varistiff.sim.joint import ControllerSpec, simulate_batch
from varistiff.sweep import fields as F
from varistiff.sweep import kinds
from varistiff.sweep import robustness_kind as RK
from varistiff.sweep.robustness_kind import SCENARIOS, SEED_MAX, faster_fraction, statistics
from varistiff.sweep.run import joint_of

#: The controllers compared: every joint controller of the core with feedback (all but the
#: open loop "none"), name -> kind.
CONTROLLERS = {k: k for k in JOINT_CONTROLLERS if k != "none"}
STEP_SIZE, STEP_T0, STEP_DURATION, DURATION = 0.3, 1.5, 1.0, 5.0
PRESET = RK.PRESET
#: Scenarios (:data:`SCENARIOS`): the paper's settle-then-step, or a hard impact on the
#: link at rest (Fig. 17: a 40 N m, 10 ms smooth torque pulse at IMPACT_T0).
IMPACT_AMPLITUDE, IMPACT_WIDTH, IMPACT_T0, IMPACT_DURATION = 40.0, 0.01, 0.5, 4.0
#: Error sources that :func:`restrict` can switch on one at a time ("friction" is the
#: viscous friction and spring damping, "saturation" the drawn motor torque limit).
SOURCES = (
    "coulomb",
    "friction",
    "quantisation",
    "noise",
    "delay",
    "inertia",
    "stiffness",
    "saturation",
)
# The study (and its table in docs/robustness.md) runs on the reduced model (6)-(7), the
# paper's design model; the library's default is the full model (4).
MODEL = "reduced"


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
    out = []
    for i in range(n):
        out.append(
            Case(
                inertia_factor_theta=float(rng.uniform(0.7, 1.3)),
                inertia_factor_q=float(rng.uniform(0.7, 1.3)),
                stiffness_factor=float(rng.uniform(0.7, 1.3)),
                dissipation=drawn_dissipation(rng),
                noise=case_noise(seed, i),
                delay_steps=1,
                tau_max=float(rng.uniform(30.0, 60.0)),
            )
        )
    return out


def restrict(c: Case, sources: Any) -> Case:
    """``c`` with only the error sources named in ``sources`` (a subset of
    :data:`SOURCES`, or ``None`` for all of them) left on; the others nominal (no friction,
    ideal sensors, no delay, nominal inertias and stiffness map, the nominal torque
    limit)."""
    if sources is None:
        return c
    on = _check_sources(sources)
    return replace(
        c,
        inertia_factor_theta=c.inertia_factor_theta if "inertia" in on else 1.0,
        inertia_factor_q=c.inertia_factor_q if "inertia" in on else 1.0,
        stiffness_factor=c.stiffness_factor if "stiffness" in on else 1.0,
        dissipation=restricted_dissipation(c.dissipation, on),
        noise=restricted_noise(c.noise, on),
        delay_steps=c.delay_steps if "delay" in on else 0,
        tau_max=c.tau_max if "saturation" in on else float("nan"),
    )


def _check_sources(sources: Any) -> set[str]:
    return check_sources(sources, SOURCES)


def _plant(nominal: Joint, c: Case) -> Joint:
    return perturbed_joint(
        nominal, f"{nominal.name}-perturbed", c.stiffness_factor, c.inertia_factor_theta,
        c.inertia_factor_q, None if np.isnan(c.tau_max) else c.tau_max,
    )


def _metrics(r) -> dict[str, float]:
    """Metrics of the step scenario: ``stable`` (completed, finite, the link within half
    the step of its reference in the last second), ``settling_time`` (into 2 % of the step
    after the move, s; :func:`varistiff.results.metrics.settling_after`) and ``residual_rms``
    (last second, rad)."""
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
    nan = float("nan")
    return {
        "stable": stable,
        "settling_time": M.settling_after(t, err, t_end, 0.02 * STEP_SIZE) if stable else nan,
        "residual_rms": M.deviation_rms(err[last]),
    }


def impact_metrics(r) -> dict[str, float]:
    """Metrics of the impact scenario: ``stable`` (completed, finite, the link back within
    half the peak excursion in the last second), ``settling_time`` (into 2 % of the peak
    excursion |q - q_d| after the impact, s), ``residual_rms`` (last second, rad) and
    ``energy_decay`` (time to 5 % of the peak oscillation energy, s; nan if never)."""
    nan = float("nan")
    if r.n_samples == 0:
        return {"stable": False, "settling_time": nan, "residual_rms": nan, "energy_decay": nan}
    t = r["t"]
    err = r["q"] - r["q_d"]
    hit = t >= IMPACT_T0
    peak = float(np.max(np.abs(err[hit]))) if np.any(hit) else nan
    last = t > t[-1] - 1.0
    stable = bool(
        r.completed
        and np.all(np.isfinite(err))
        and t[-1] >= IMPACT_DURATION - 1e-9
        and np.max(np.abs(err[last])) < 0.5 * peak
    )
    return {
        "stable": stable,
        "settling_time": M.settling_after(t, err, IMPACT_T0, 0.02 * peak) if stable else nan,
        "residual_rms": M.deviation_rms(err[last]),
        "energy_decay": M.energy_decay_time(r, IMPACT_T0) if stable else nan,
    }


# the checks of a study's arguments (shared with the robot's study)
_check_study_args = RK.check_study_args
_check_options = RK.check_options


def _controller_spec(ctrl: Any, delay_steps: int) -> ControllerSpec:
    """The :class:`ControllerSpec` of a study entry: a kind name or a dict of
    ``ControllerSpec`` fields (``kind`` included); the case's delay is added."""
    kw = {"kind": ctrl} if isinstance(ctrl, str) else dict(ctrl)
    extra = dict(kw.pop("extra", {}))
    extra["delay_steps"] = delay_steps
    return ControllerSpec(**kw, extra=extra)


def case_run(
    nominal: Joint,
    c: Case,
    controller: Any,
    *,
    preset: float = PRESET,
    scenario: str = "step",
) -> dict[str, Any]:
    """The :func:`simulate_batch` case of one drawn case ``c`` under ``controller`` (a kind
    name or a dict of :class:`ControllerSpec` fields) at ``preset`` (fraction in [0, 1])
    in ``scenario`` (``"step"`` or ``"impact"``)."""
    sigma = nominal.element.sigma_from_fraction(preset)
    run = dict(
        joint=_plant(nominal, c),
        controller_joint=nominal,
        controller=_controller_spec(controller, c.delay_steps),
        sigma=sigma,
        dissipation=c.dissipation,
        noise=c.noise,
        model=MODEL,
    )
    if scenario == "impact":
        run.update(
            duration=IMPACT_DURATION,
            disturbance=Pulse(amplitude=IMPACT_AMPLITUDE, t0=IMPACT_T0, width=IMPACT_WIDTH),
        )
    else:
        phi0 = 0.5 * nominal.element.phi_limit(sigma)
        run.update(
            reference=Step(0.0, STEP_SIZE, STEP_T0, STEP_DURATION),
            duration=DURATION,
            initial=InitialState(theta=phi0),
        )
    return run


def design_controllers(design: str | None) -> dict[str, Any]:
    """The controllers of ``varistiff robustness --design``: None the core's design
    (robust), "robust" or "paper" that design of state-feedback, "both" the paper's
    design added as state-feedback-paper."""
    ctrls: dict[str, Any] = dict(CONTROLLERS)
    if design == "both":
        ctrls["state-feedback-paper"] = {"kind": "state-feedback", "design": "paper"}
    elif design is not None:
        ctrls["state-feedback"] = {"kind": "state-feedback", "design": design}
    return ctrls


@functools.lru_cache(maxsize=8)
def _draws(n: int, seed: int, sources: tuple[str, ...] | None) -> list[Case]:
    return [restrict(c, sources) for c in draw_cases(n, seed)]


@dataclass(frozen=True)
class JointPhysics:
    """How a robustness case of a single joint is simulated and measured (the physics of
    :mod:`varistiff.sweep.robustness_kind` on a joint): a chunk's cases in one
    ``simulate_batch`` (the core's parallel batch), measured by :func:`_metrics` or
    :func:`impact_metrics`."""

    controllers = CONTROLLERS
    sources = SOURCES
    extra_metrics: tuple[str, ...] = ()
    controller_fields = F.CONTROLLER
    controller_kind_key = "kind"
    controller_kinds = tuple(CONTROLLERS)

    def duration(self, scenario: str) -> float:
        """Simulated seconds of one case."""
        return IMPACT_DURATION if scenario == "impact" else DURATION

    def named_controller(self, name: str) -> Any:
        """The controller of a study file's ``name = "kind"`` entry."""
        return name

    def joint_tables(self, joint: str) -> dict[str, Any]:
        """The joint-file tables of ``joint`` (a built-in name or a joint file)."""
        return joint_file.to_dict(resolve_joint(joint))

    def run_cases(self, study, cases, control=None):
        """(:class:`~varistiff.sweep.robustness_kind.Outcome` or None (not finished) per
        case, interrupted) of the study's ``cases``; a configuration the core rejects
        raises its VaristiffError."""
        opts = study.robustness
        nominal = joint_of(study.joint_tables)
        draws = _draws(study.draws, study.seed, opts.sources)
        ctrls = dict(opts.controllers)
        entries = [
            case_run(
                nominal,
                draws[c.values["draw"]],
                ctrls[c.values["controller"]],
                preset=opts.preset,
                scenario=opts.scenario,
            )
            for c in cases
        ]
        stopped = False
        try:
            results = simulate_batch(entries, raise_on_error=False, progress=False, control=control)
        except SimulationInterrupted as exc:
            results, stopped = exc.result, True
        measure = impact_metrics if opts.scenario == "impact" else _metrics
        outcomes = [
            None
            if r.params.get("interrupted")
            else RK.Outcome(measure(r), bool(r.completed), r.error, result=r)
            for r in results
        ]
        return outcomes, stopped


#: The single joint's physics, registered for the robustness kind.
PHYSICS = JointPhysics()
kinds.register_physics(RK.KIND, "joint", PHYSICS)


def study(
    joint_name: str,
    n_cases: int,
    seed: int = 0,
    *,
    control: Any = None,
    progress: Any = None,
    preset: float = PRESET,
    scenario: str = "step",
    sources: Any = None,
    controllers: dict[str, Any] | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    cases_file: str | Path | None = None,
    reactions: Any = None,
    errors: str | None = None,
    contact: str | None = None,
    band: tuple[float, float] | None = None,
) -> dict[str, Any]:
    """Runs the study; returns per controller stable_fraction, settling_time_median,
    residual_rms_median (and the per-case values; the impact scenario adds
    energy_decay_median and, when "pd" is among the controllers, the fraction of cases
    decaying at least twice as fast as motor PD). n_cases in [0, 100000], seed in
    [0, 2^32 - 1], preset a fraction in [0, 1], scenario "step", "impact" or "collision",
    sources the error sources left on (:data:`SOURCES`, None: all), controllers name ->
    kind or dict of :class:`ControllerSpec` fields (None: :data:`CONTROLLERS`; the
    collision scenario: one, default motor PD).

    The collision scenario (docs/safety.md, :mod:`varistiff.studies.collision`) runs the
    joint as the one-link robot with the collision observer, one case per draw and
    reaction (``reactions``: a subset of :data:`varistiff.model.observer.REACTIONS`, None: all),
    with ``errors`` "testbed" (None: the default, a drawn test bench per case) or
    "robustness" (this study's drawn errors, with ``sources``), ``contact`` "pulse" (None:
    the default, a torque pulse during the move) or "wall" (a wall in the move's way, the
    clamping contact) and ``band`` (the observer's band-pass ``(low_hz, high_hz)``, Hz;
    None: none);
    it returns ``collision`` (detection rates and delays per impact amplitude, the
    smallest impact detected in 99 % of cases, false positives per hour) and
    ``reactions`` (peak spring torque, link excursion and path deviation per reaction)
    instead of ``controllers``.

    The cases run as the robustness study kind of the sweep engine, on the robot's
    code path (:func:`varistiff.sweep.robustness_kind.run_study`): in this process by
    default (chunks of the
    core's parallel batch on all cores), or on Dask with ``workers`` (a LocalCluster of
    that many processes, 1..1024) or ``scheduler`` (``tcp://HOST:PORT`` of a running
    cluster); the result is the same. progress: None (a bar on a terminal), False, or a
    callable ``(done, total)`` of cases. Ctrl-C (or ``control.cancel()``) raises
    :class:`SimulationInterrupted` whose ``result`` is the study over the cases that
    finished (``"partial": True``). cases_file: also write the finished cases, one row per
    case and controller, to this Parquet file (the columns of ``varistiff sweep``'s
    cases.parquet), also when interrupted."""
    _check_study_args(n_cases, seed)
    _check_options(preset, scenario)
    if sources is not None:
        _check_sources(sources)
    collision = scenario == "collision"
    ctrls = dict(CONTROLLERS if controllers is None and not collision else controllers or {})
    options = RK.Options(
        scenario=scenario,
        preset=preset,
        controllers=tuple(ctrls.items()),
        sources=None if sources is None else tuple(sorted(set(sources))),
        system="joint",
        **({"reactions": RK.check_reactions(reactions)} if reactions is not None else {}),
        **({"errors": errors} if errors is not None else {}),
        **({"contact": contact} if contact is not None else {}),
        **({"band": band} if band is not None else {}),
    )
    sweep = RK.robustness_study(joint_name, n_cases, seed, options)
    head = {
        "joint": joint_name,
        "cases": n_cases,
        "seed": seed,
        "preset": preset,
        "scenario": scenario,
    }
    if sources is not None:
        head["sources"] = sorted(set(sources))
    return RK.run_study(
        sweep,
        head,
        workers=workers,
        scheduler=scheduler,
        control=control,
        progress=progress,
        cases_file=cases_file,
    )


def summarise(
    head: dict[str, Any],
    results: list,
    n_cases: int,
    names: list[str] | None = None,
    partial: bool = False,
) -> dict[str, Any]:
    """Per-controller statistics over the finished runs (all of them unless ``partial``):
    ``results`` holds ``n_cases`` :class:`SimulationResult` per controller of ``names``,
    in order (for callers that run the :func:`case_run` batch themselves)."""
    names = list(CONTROLLERS) if names is None else names
    impact = head.get("scenario") == "impact"
    out: dict[str, Any] = {**head, "controllers": {}}
    if partial:
        out["partial"] = True
    per = {}
    for k, ctrl in enumerate(names):
        runs = results[k * n_cases : (k + 1) * n_cases]
        runs = [r for r in runs if not r.params.get("interrupted")]
        per[ctrl] = [(impact_metrics if impact else _metrics)(r) for r in runs]
    out["controllers"] = statistics(per, impact, partial)
    return out


__all__ = [
    "CONTROLLERS",
    "ENCODER_COUNTS",
    "PHYSICS",
    "SCENARIOS",
    "SEED_MAX",
    "SOURCES",
    "Case",
    "case_noise",
    "case_run",
    "design_controllers",
    "draw_cases",
    "drawn_dissipation",
    "faster_fraction",
    "impact_metrics",
    "restrict",
    "scaled_element",
    "statistics",
    "study",
    "summarise",
]
