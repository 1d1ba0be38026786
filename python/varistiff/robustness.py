"""Monte-Carlo robustness study of the controllers under model errors (docs/robustness.md).

Each case draws, with a seeded generator: plant inertias J_theta, J_q scaled by U(0.7, 1.3),
the stiffness map scaled by U(0.7, 1.3), viscous and Coulomb friction on motor and link and
intrinsic spring damping, Gaussian sensor noise and encoder quantisation, one control step of
delay and a motor torque limit; the controller keeps the nominal model. The scenario is the
paper's settle-then-step (Figs. 12-14) or a hard impact on the link at rest (Fig. 17);
the preset is a parameter. Every error source can be switched on alone (``sources``), which
is how the per-source table of docs/robustness.md is made
(``benchmarks/robustness_sources.py``). The cases run through the sweep engine as the
robustness study kind (:mod:`varistiff.sweep.robustness_kind`): in this process on all
cores by default, or on a Dask cluster.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.ma  # noqa: F401 (nanmedian loads it lazily: here, so a Ctrl-C summary is quick)

from varistiff.elements import ElasticElement
from varistiff.joints import Joint
from varistiff.scenario import Dissipation, InitialState, SensorNoise, Step
from varistiff.simulation import ControllerSpec

CONTROLLERS = {"state-feedback": "state-feedback", "pd": "pd", "fixed-gain": "fixed-gain"}
STEP_SIZE, STEP_T0, STEP_DURATION, DURATION = 0.3, 1.5, 1.0, 5.0
PRESET = 0.5
#: Scenarios: the paper's settle-then-step, or a hard impact on the link at rest (Fig. 17:
#: a 40 N m, 10 ms smooth torque pulse at IMPACT_T0).
SCENARIOS = ("step", "impact")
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


def drawn_dissipation(rng: np.random.Generator) -> Dissipation:
    """The friction and damping of one case, five uniform draws from ``rng`` in a fixed
    order (spring damping, motor viscous and Coulomb, link viscous and Coulomb)."""
    return Dissipation(
        d_phi=float(rng.uniform(0.0, 0.2)),
        b_theta=float(rng.uniform(0.0, 1.0)),
        fc_theta=float(rng.uniform(0.0, 0.5)),
        b_q=float(rng.uniform(0.0, 0.2)),
        fc_q=float(rng.uniform(0.0, 0.2)),
        v_s=1e-2,
    )


def case_noise(seed: int, i: int) -> SensorNoise:
    """Sensor noise and encoder quantisation of case ``i`` of the study seeded ``seed``."""
    quant = 2 * np.pi / ENCODER_COUNTS
    return SensorNoise(
        theta_std=1e-5,
        q_std=1e-5,
        dtheta_std=1e-3,
        dq_std=1e-3,
        theta_quant=quant,
        q_quant=quant,
        seed=seed * 100003 + i,
    )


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
    from dataclasses import replace

    on = _check_sources(sources)
    d, n = c.dissipation, c.noise
    dis = Dissipation(
        d_phi=d.d_phi if "friction" in on else 0.0,
        b_theta=d.b_theta if "friction" in on else 0.0,
        fc_theta=d.fc_theta if "coulomb" in on else 0.0,
        b_q=d.b_q if "friction" in on else 0.0,
        fc_q=d.fc_q if "coulomb" in on else 0.0,
        v_s=d.v_s,
    )
    noisy, quant = "noise" in on, "quantisation" in on
    noise = SensorNoise(
        theta_std=n.theta_std if noisy else 0.0,
        q_std=n.q_std if noisy else 0.0,
        dtheta_std=n.dtheta_std if noisy else 0.0,
        dq_std=n.dq_std if noisy else 0.0,
        theta_quant=n.theta_quant if quant else 0.0,
        q_quant=n.q_quant if quant else 0.0,
        seed=n.seed,
    )
    return replace(
        c,
        inertia_factor_theta=c.inertia_factor_theta if "inertia" in on else 1.0,
        inertia_factor_q=c.inertia_factor_q if "inertia" in on else 1.0,
        stiffness_factor=c.stiffness_factor if "stiffness" in on else 1.0,
        dissipation=dis,
        noise=noise,
        delay_steps=c.delay_steps if "delay" in on else 0,
        tau_max=c.tau_max if "saturation" in on else float("nan"),
    )


def _check_sources(sources: Any) -> set[str]:
    from varistiff.errors import ParameterError

    on = set(sources)
    bad = sorted(on - set(SOURCES))
    if bad:
        raise ParameterError(
            f"source = {bad[0]!r} is unknown: valid are {', '.join(SOURCES)}", "sources"
        )
    return on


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
        tau_theta_max=i["tau_theta_max"] if np.isnan(c.tau_max) else c.tau_max,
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
    return {
        "stable": stable,
        "settling_time": _settling(t, err, t_end, 0.02 * STEP_SIZE) if stable else float("nan"),
        "residual_rms": float(np.sqrt(np.mean((err[last] - np.mean(err[last])) ** 2))),
    }


def _settling(t: np.ndarray, err: np.ndarray, t_from: float, tol: float) -> float:
    """Time after ``t_from`` from which |err| stays within ``tol`` (0 if always; nan if
    it is outside at the end)."""
    after = t >= t_from
    outside = np.nonzero(np.abs(err[after]) > tol)[0]
    if len(outside) == 0:
        return 0.0
    if outside[-1] == np.count_nonzero(after) - 1:
        return float("nan")
    return float(t[after][outside[-1] + 1] - t_from)


def impact_metrics(r) -> dict[str, float]:
    """Metrics of the impact scenario: ``stable`` (completed, finite, the link back within
    half the peak excursion in the last second), ``settling_time`` (into 2 % of the peak
    excursion |q - q_d| after the impact, s), ``residual_rms`` (last second, rad) and
    ``energy_decay`` (time to 5 % of the peak oscillation energy, s; nan if never)."""
    from varistiff.metrics import energy_decay_time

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
        "settling_time": _settling(t, err, IMPACT_T0, 0.02 * peak) if stable else nan,
        "residual_rms": float(np.sqrt(np.mean((err[last] - np.mean(err[last])) ** 2))),
        "energy_decay": energy_decay_time(r, IMPACT_T0) if stable else nan,
    }


SEED_MAX = 2**32 - 1


def _check_study_args(n_cases: Any, seed: Any) -> None:
    from varistiff.errors import ParameterError

    for name, v, hi in (("n_cases", n_cases, 100_000), ("seed", seed, SEED_MAX)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 0 <= v <= hi:
            raise ParameterError(
                f"{name} = {v!r} must be an integer in [0, {hi}]", name, None, 0.0, float(hi)
            )


def _check_options(preset: Any, scenario: Any) -> None:
    from varistiff.errors import ParameterError

    if scenario not in SCENARIOS:
        raise ParameterError(
            f"scenario = {scenario!r} is unknown: valid are {', '.join(SCENARIOS)}", "scenario"
        )
    ok = isinstance(preset, (int, float, np.floating)) and not isinstance(preset, bool)
    if not ok or not 0.0 <= float(preset) <= 1.0:
        raise ParameterError(
            f"preset = {preset!r} must be a number in [0, 1]", "preset", None, 0.0, 1.0
        )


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
    from varistiff.scenario import Pulse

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
) -> dict[str, Any]:
    """Runs the study; returns per controller stable_fraction, settling_time_median,
    residual_rms_median (and the per-case values; the impact scenario adds
    energy_decay_median and, when "pd" is among the controllers, the fraction of cases
    decaying at least twice as fast as motor PD). n_cases in [0, 100000], seed in
    [0, 2^32 - 1], preset a fraction in [0, 1], scenario "step" or "impact", sources the
    error sources left on (:data:`SOURCES`, None: all), controllers name -> kind or dict of
    :class:`ControllerSpec` fields (None: :data:`CONTROLLERS`).

    The cases run as the robustness study kind of the sweep engine
    (:mod:`varistiff.sweep.robustness_kind`): in this process by default (chunks of the
    core's parallel batch on all cores), or on Dask with ``workers`` (a LocalCluster of
    that many processes, 1..1024) or ``scheduler`` (``tcp://HOST:PORT`` of a running
    cluster); the result is the same. progress: None (a bar on a terminal), False, or a
    callable ``(done, total)`` of cases. Ctrl-C (or ``control.cancel()``) raises
    :class:`SimulationInterrupted` whose ``result`` is the study over the cases that
    finished (``"partial": True``). cases_file: also write the finished cases, one row per
    case and controller, to this Parquet file (the columns of ``varistiff sweep``'s
    cases.parquet), also when interrupted."""
    from varistiff.errors import SimulationInterrupted
    from varistiff.sweep import robustness_kind as RK
    from varistiff.sweep.in_process import run_rows

    _check_study_args(n_cases, seed)
    _check_options(preset, scenario)
    if sources is not None:
        _check_sources(sources)
    ctrls = dict(CONTROLLERS if controllers is None else controllers)
    options = RK.Options(
        scenario=scenario, preset=preset, controllers=tuple(ctrls.items()),
        sources=None if sources is None else tuple(sorted(set(sources))),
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
    if cases_file is not None:
        from varistiff.sweep.store import write_cases

        # an empty file first: it loads Parquet's writer now (~0.3 s), not after a Ctrl-C
        write_cases(cases_file, [], sweep)
    if workers is None and scheduler is None:
        rows, stopped = run_rows(sweep, control=control, progress=progress)
    else:
        from varistiff.sweep.engine import run_rows as run_on_dask

        rows, stopped = run_on_dask(
            sweep, scheduler=scheduler, workers=workers, control=control,
            progress=progress if callable(progress) else None,
        )
    if cases_file is not None:
        write_cases(cases_file, rows, sweep)
    out: dict[str, Any] = {**head, "controllers": RK.summary(rows, sweep, partial=stopped)}
    if stopped:
        out["partial"] = True
        done = min((v["cases_finished"] for v in out["controllers"].values()), default=0)
        raise SimulationInterrupted(
            f"robustness study interrupted: {done} of {n_cases} cases per controller finished",
            out,
        )
    return out


def _median(x: np.ndarray) -> float:
    return float(np.nanmedian(x)) if np.any(np.isfinite(x)) else float("nan")


def statistics(
    per: dict[str, list[dict[str, Any]]], impact: bool, partial: bool = False
) -> dict[str, dict[str, Any]]:
    """Per-controller statistics: ``per`` maps each controller's name to the metrics of its
    finished cases (dicts of ``stable``, ``settling_time``, ``residual_rms`` and, for the
    impact scenario, ``energy_decay``), in draw order."""
    out: dict[str, Any] = {}
    decay: dict[str, np.ndarray] = {}
    for ctrl, ms in per.items():
        n = len(ms)
        ts = np.array([m["settling_time"] for m in ms])
        rr = np.array([m["residual_rms"] for m in ms])
        stable = np.array([m["stable"] for m in ms])
        entry = {
            "stable_fraction": float(np.mean(stable)) if n else float("nan"),
            "settling_time_median": _median(ts),
            "settled_fraction": float(np.mean(np.isfinite(ts))) if n else float("nan"),
            "residual_rms_median": _median(rr),
            "settling_times": ts.tolist(),
            "residual_rms": rr.tolist(),
        }
        if impact:
            ed = np.array([m["energy_decay"] for m in ms])
            entry["energy_decay_median"] = _median(ed)
            entry["energy_decays"] = ed.tolist()
            if not partial:
                decay[ctrl] = ed
        if partial:
            entry["cases_finished"] = n
        out[ctrl] = entry
    if "pd" in decay:
        for ctrl, ed in decay.items():
            if ctrl != "pd":
                out[ctrl]["faster_than_pd_fraction"] = faster_fraction(ed, decay["pd"])
    return out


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


def faster_fraction(t: np.ndarray, t_ref: np.ndarray, factor: float = 2.0) -> float:
    """Fraction of cases whose energy decay ``t`` is at least ``factor`` times faster than
    ``t_ref`` of the same case (a finite ``t`` against a reference that never decays
    counts as faster; a ``t`` that never decays never does)."""
    t, t_ref = np.asarray(t, float), np.asarray(t_ref, float)
    if len(t) == 0:
        return float("nan")
    ok = np.isfinite(t) & (~np.isfinite(t_ref) | (factor * t <= t_ref))
    return float(np.mean(ok))


def _summary(
    head: dict[str, Any], results: list, n_cases: int, partial: bool = False
) -> dict[str, Any]:
    """The summary over :data:`CONTROLLERS` (kept for callers of the earlier API)."""
    return summarise(head, results, n_cases, list(CONTROLLERS), partial)
