"""Monte-Carlo robustness study of the robot controllers under model errors (issue 14.3,
docs/robustness.md "The multi-joint arms"): the single joint's study
(:mod:`varistiff.robustness`) on a robot with a VSA in every joint.

Each case draws, with a seeded generator, per joint: the motor inertia J_theta,i and the
stiffness map of joint i scaled by U(0.7, 1.3), and the mass and inertia of link i scaled
by U(0.7, 1.3) (the plant's URDF; the controller keeps the nominal URDF and joints); per
case (the robot model has one dissipation for all joints): viscous and Coulomb friction on
motor and link and spring damping; Gaussian sensor noise and encoder quantisation on every
joint (one seeded stream); one control step of delay. Not drawn: the motor torque limit
(the robot plant has no limit of its own, the controller clamps to its model's). The
scenario is a move of every joint by :data:`STEP_SIZE` from a loaded configuration, or a
hard impact on :data:`IMPACT_JOINT` at rest. Cases run on a few threads (the core releases
the GIL).
"""

from __future__ import annotations

import math
import tempfile
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from varistiff._core import RunControl
from varistiff.errors import ParameterError, SimulationInterrupted
from varistiff.joints import Joint
from varistiff.robot import Robot, simulate_robot
from varistiff.robustness import (
    MODEL,
    SCENARIOS,
    _check_options,
    _check_study_args,
    _median,
    case_noise,
    drawn_dissipation,
    faster_fraction,
    scaled_element,
)
from varistiff.sampled_loop import PoorlyDampedWarning
from varistiff.scenario import Dissipation, SensorNoise

#: The controllers compared: name -> keywords of :func:`varistiff.simulate` for a robot.
CONTROLLERS: dict[str, dict[str, Any]] = {
    "state-feedback": {"controller": "state-feedback", "design": "robust", "sampling_aware": False},
    "state-feedback-paper": {"controller": "state-feedback", "design": "paper",
                             "sampling_aware": False},
    "modal": {"controller": "modal", "design": "robust", "sampling_aware": False},
    "modal-paper": {"controller": "modal", "design": "paper", "sampling_aware": False},
    "fixed-gain": {"controller": "fixed-gain"},
    "pd": {"controller": "pd"},
}
#: Error sources drawn (see the module doc).
SOURCES = ("coulomb", "friction", "quantisation", "noise", "delay", "inertia", "stiffness")
STEP_SIZE, STEP_T0, STEP_DURATION, DURATION = 0.2, 0.5, 1.0, 4.0
#: A 30 N m, 10 ms smooth torque pulse on joint IMPACT_JOINT (counted from 1) at IMPACT_T0.
IMPACT_JOINT, IMPACT_AMPLITUDE, IMPACT_WIDTH, IMPACT_T0, IMPACT_DURATION = 1, 30.0, 0.01, 0.5, 3.0
JOINTS = "vs_joint"
THREADS = 2


@dataclass(frozen=True)
class RobotCase:
    """One drawn set of model errors, per joint where the robot model allows it."""

    link_factor: tuple[float, ...]
    j_theta_factor: tuple[float, ...]
    stiffness_factor: tuple[float, ...]
    dissipation: Dissipation
    noise: SensorNoise
    delay_steps: int


def draw_cases(n_cases: int, n_joints: int, seed: int) -> list[RobotCase]:
    """``n_cases`` reproducible cases for a robot of ``n_joints`` joints from ``seed``."""
    rng = np.random.default_rng(seed)

    def per_joint() -> tuple[float, ...]:
        return tuple(float(x) for x in rng.uniform(0.7, 1.3, n_joints))

    out = []
    for i in range(n_cases):
        out.append(
            RobotCase(
                link_factor=per_joint(),
                j_theta_factor=per_joint(),
                stiffness_factor=per_joint(),
                dissipation=drawn_dissipation(rng),
                noise=case_noise(seed, i),
                delay_steps=1,
            )
        )
    return out


def scaled_urdf(urdf: Path, factors: tuple[float, ...], out: Path) -> Path:
    """Writes ``urdf`` with the mass and inertia of the child link of its i-th actuated
    joint scaled by ``factors[i]`` to ``out`` (the centres of mass stay)."""
    tree = ET.parse(urdf)
    root = tree.getroot()
    links = {ln.get("name"): ln for ln in root.findall("link")}
    joints = [j for j in root.findall("joint") if j.get("type") in ("revolute", "continuous")]
    if len(joints) != len(factors):
        raise ParameterError(
            f"{len(factors)} link factors for {len(joints)} joints of {urdf}", "link_factor"
        )
    for j, f in zip(joints, factors, strict=True):
        child = j.find("child")
        inertial = None if child is None else links[child.get("link")].find("inertial")
        if inertial is None:
            continue
        mass = inertial.find("mass")
        if mass is not None:
            mass.set("value", repr(f * float(mass.get("value", "0"))))
        inertia = inertial.find("inertia")
        if inertia is not None:
            for k, v in inertia.attrib.items():
                inertia.set(k, repr(f * float(v)))
    tree.write(out)
    return out


def _plant_joint(j: Joint, j_theta: float, stiffness: float) -> Joint:
    i = j.inertias
    return Joint(
        scaled_element(j.element, stiffness),
        j_theta=i["J_theta"] * j_theta,
        j_q=i["J_q"],
        j_c=i["J_c"],
        j_r=i["J_r"],
        j_sigma=i["J_sigma"],
        gear_ratio=i["gear_ratio"],
        tau_theta_max=i["tau_theta_max"],
        name=f"{j.name}-perturbed",
    )


def restrict(c: RobotCase, sources: Any) -> RobotCase:
    """``c`` with only the error sources in ``sources`` (a subset of :data:`SOURCES`, or
    None for all) left on."""
    if sources is None:
        return c
    from dataclasses import replace

    on = set(sources)
    bad = sorted(on - set(SOURCES))
    if bad:
        raise ParameterError(
            f"source = {bad[0]!r} is unknown: valid are {', '.join(SOURCES)}", "sources"
        )
    d, nz = c.dissipation, c.noise
    ones = tuple(1.0 for _ in c.link_factor)
    fric, coul, noisy, quant = ("friction" in on, "coulomb" in on, "noise" in on,
                                "quantisation" in on)
    return replace(
        c,
        link_factor=c.link_factor if "inertia" in on else ones,
        j_theta_factor=c.j_theta_factor if "inertia" in on else ones,
        stiffness_factor=c.stiffness_factor if "stiffness" in on else ones,
        dissipation=Dissipation(
            d_phi=d.d_phi if fric else 0.0,
            b_theta=d.b_theta if fric else 0.0,
            fc_theta=d.fc_theta if coul else 0.0,
            b_q=d.b_q if fric else 0.0,
            fc_q=d.fc_q if coul else 0.0,
            v_s=d.v_s,
        ),
        noise=SensorNoise(
            theta_std=nz.theta_std if noisy else 0.0,
            q_std=nz.q_std if noisy else 0.0,
            dtheta_std=nz.dtheta_std if noisy else 0.0,
            dq_std=nz.dq_std if noisy else 0.0,
            theta_quant=nz.theta_quant if quant else 0.0,
            q_quant=nz.q_quant if quant else 0.0,
            seed=nz.seed,
        ),
        delay_steps=c.delay_steps if "delay" in on else 0,
    )


def start_configuration(n: int) -> list[float]:
    """A configuration where gravity loads every joint: q_i from 0.3 down to -0.2 rad."""
    return [float(x) for x in np.linspace(0.3, -0.2, n)]


def _deviation(r, last: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per sample, the worst joint's |e_i - e_i,final| (e = q - q_d, e_final its mean over
    the last second), and e_final per joint. The controller's gravity model is the nominal
    URDF's, so drawn link masses leave a static error e_final that no controller (12)
    removes; the transient is measured against it, the offset reported apart."""
    e = r.joint("q") - r.joint("q_d")
    final = np.mean(e[:, last], axis=1)
    return np.max(np.abs(e - final[:, None]), axis=0), final


def _settling(t: np.ndarray, err: np.ndarray, t_from: float, tol: float) -> float:
    after = t >= t_from
    outside = np.nonzero(err[after] > tol)[0]
    if len(outside) == 0:
        return 0.0
    if outside[-1] == np.count_nonzero(after) - 1:
        return float("nan")
    return float(t[after][outside[-1] + 1] - t_from)


def metrics(r, scenario: str) -> dict[str, float]:
    """``stable`` (completed, finite, the static error below half the step and the worst
    joint's oscillation about it in the last second below half the step (the impact: its
    peak excursion)), ``settling_time`` (the worst joint into 2 % of that scale about its
    final value, s), ``residual_rms`` (last second, every joint's deviation from its mean,
    rad), ``static_error`` (the worst joint's mean error in the last second, rad) and, for
    the impact, ``energy_decay`` (time to 5 % of the peak energy, s)."""
    from varistiff.metrics import energy_decay_time

    nan = float("nan")
    out = {"stable": False, "settling_time": nan, "residual_rms": nan, "static_error": nan}
    if scenario == "impact":
        out["energy_decay"] = nan
    t = np.asarray(r["t"])
    if len(t) == 0:
        return out
    last = t > t[-1] - 1.0
    dev, final = _deviation(r, last)
    if scenario == "impact":
        t_from, end = IMPACT_T0, IMPACT_DURATION
        hit = t >= IMPACT_T0
        scale = float(np.max(dev[hit])) if np.any(hit) else nan
    else:
        t_from, end, scale = STEP_T0 + STEP_DURATION, DURATION, STEP_SIZE
    finite = bool(np.all(np.isfinite(dev)))
    static = float(np.max(np.abs(final))) if finite else nan
    stable = bool(
        r.completed
        and finite
        and t[-1] >= end - 1e-9
        and static < 0.5 * STEP_SIZE
        and np.max(dev[last]) < 0.5 * scale
    )
    out["stable"] = stable
    out["static_error"] = static
    if finite:
        e = r.joint("q")[:, last] - r.joint("q_d")[:, last]
        out["residual_rms"] = float(np.sqrt(np.mean((e - final[:, None]) ** 2)))
    if stable:
        out["settling_time"] = _settling(t, dev, t_from, 0.02 * scale)
        if scenario == "impact":
            out["energy_decay"] = energy_decay_time(r, IMPACT_T0)
    return out


def run_case(
    nominal: Robot, c: RobotCase, ctrl: dict[str, Any], preset: float, scenario: str,
    workdir: Path, k: int, control: Any = None,
) -> dict[str, float]:
    """One case under one controller: the metrics of :func:`metrics`. ``k`` names the
    case's URDF file in ``workdir``; ``control`` (a RunControl) can cancel the run."""
    urdf = scaled_urdf(nominal.urdf, c.link_factor, workdir / f"case{k}.urdf")
    joints = [
        _plant_joint(j, a, b)
        for j, a, b in zip(nominal.joints, c.j_theta_factor, c.stiffness_factor, strict=True)
    ]
    plant = Robot(urdf, joints=joints)
    q0 = start_configuration(nominal.n)
    kw: dict[str, Any] = dict(
        preset=preset, q0=q0, model=MODEL, dissipation=c.dissipation, noise=c.noise,
        delay_steps=c.delay_steps, controller_robot=nominal, control=control, **ctrl,
    )
    if scenario == "impact":
        kw.update(reference="hold", duration=IMPACT_DURATION, impact_time=IMPACT_T0,
                  impact=(IMPACT_JOINT, IMPACT_AMPLITUDE, IMPACT_WIDTH))
    else:
        kw.update(reference="step", amplitude=STEP_SIZE, t0=STEP_T0,
                  move_duration=STEP_DURATION, duration=DURATION)
    # a study compares designs on purpose: the sampled damping is no warning here
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PoorlyDampedWarning)
        run = simulate_robot(plant, **kw)
    return metrics(run, scenario)


def _robot(name: Any) -> Robot:
    """A built-in robot or URDF (every joint :data:`JOINTS`), or a robot file (its joints)."""
    from varistiff.robot import robot as load_robot
    from varistiff.robot_file import looks_like_robot_file

    if looks_like_robot_file(name):
        return load_robot(name)
    return load_robot(name, joints=JOINTS)


def study(
    robot: Any,
    n_cases: int,
    seed: int = 0,
    *,
    preset: float = 0.5,
    scenario: str = "step",
    sources: Any = None,
    controllers: dict[str, dict[str, Any]] | None = None,
    threads: int = THREADS,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """Runs the robot study: per controller ``stable_fraction``, ``settling_time_median``,
    ``settled_fraction``, ``residual_rms_median``, ``static_error_median`` (and the
    per-case values; the impact adds ``energy_decay_median`` and
    ``faster_than_pd_fraction``, the share of cases decaying at least 2x faster than motor
    PD). robot: a built-in robot name, a URDF (every joint :data:`JOINTS`), a robot file,
    or a :class:`Robot`; n_cases in [0, 100000]; seed in [0, 2^32 - 1]; preset a fraction
    in [0, 1]; scenario "step" or "impact"; sources the error sources left on
    (:data:`SOURCES`; None: all); controllers name -> keywords (None: :data:`CONTROLLERS`);
    threads in [1, 64]; progress, when given, is called with (runs finished, runs) as each
    case under each controller ends (the CLI's bar of cases). Ctrl-C raises
    :class:`~varistiff.errors.SimulationInterrupted` carrying the study over the draws that
    every controller finished."""
    _check_study_args(n_cases, seed)
    _check_options(preset, scenario)
    if not (isinstance(threads, int) and 1 <= threads <= 64):
        raise ParameterError(f"threads = {threads!r} must be an integer in [1, 64]", "threads")
    nominal = robot if isinstance(robot, Robot) else _robot(robot)
    cases = [restrict(c, sources) for c in draw_cases(n_cases, nominal.n, seed)]
    ctrls = dict(CONTROLLERS if controllers is None else controllers)
    head: dict[str, Any] = {
        "robot": nominal.name,
        "joints": [j.name for j in nominal.joints],
        "cases": n_cases,
        "seed": seed,
        "preset": preset,
        "scenario": scenario,
        "sources": sorted(SOURCES if sources is None else set(sources)),
    }
    names = list(ctrls)
    # draw by draw, every controller of a draw together: an interrupted study compares the
    # controllers on the same draws (as the joint's study does)
    jobs = [(name, k, c) for k, c in enumerate(cases) for name in names]
    control = RunControl()
    with tempfile.TemporaryDirectory(prefix="varistiff-robot-study-") as tmp:
        work = Path(tmp)
        with ThreadPoolExecutor(max_workers=threads) as pool:
            # job j's own URDF file: two controllers of one draw run at the same time
            futures = [
                pool.submit(run_case, nominal, c, ctrls[name], float(preset), scenario, work,
                            j, control)
                for j, (name, k, c) in enumerate(jobs)
            ]
            try:
                for finished, _ in enumerate(as_completed(futures), 1):
                    if progress is not None:
                        progress(finished, len(futures))
                flat = [f.result() for f in futures]
            except KeyboardInterrupt:
                control.cancel()
                for f in futures:
                    f.cancel()
                wait(futures)
                done = _complete_draws(futures, len(names))
                part = [futures[k * len(names) + i].result()
                        for i in range(len(names)) for k in range(done)]
                partial = summarise({**head, "cases": done, "cases_requested": n_cases,
                                     "partial": True}, part, done, names)
                raise SimulationInterrupted(
                    f"robot study interrupted after {done} of {n_cases} draws", partial
                ) from None
    results = [flat[k * len(names) + i] for i in range(len(names)) for k in range(n_cases)]
    return summarise(head, results, n_cases, names)


def _complete_draws(futures: list, per_draw: int) -> int:
    """How many leading draws finished under every controller (no error, not cancelled)."""
    done = 0
    for k in range(len(futures) // per_draw):
        group = futures[k * per_draw : (k + 1) * per_draw]
        if not all(f.done() and not f.cancelled() and f.exception() is None for f in group):
            break
        done += 1
    return done


def summarise(
    head: dict[str, Any], results: list[dict[str, float]], n_cases: int, names: list[str]
) -> dict[str, Any]:
    """Per-controller statistics: ``results`` holds ``n_cases`` metrics per controller of
    ``names``, in order."""
    impact = head.get("scenario") == "impact"
    out: dict[str, Any] = {**head, "controllers": {}}
    decay: dict[str, np.ndarray] = {}
    for k, name in enumerate(names):
        ms = results[k * n_cases : (k + 1) * n_cases]
        ts = np.array([m["settling_time"] for m in ms], float)
        rr = np.array([m["residual_rms"] for m in ms], float)
        stable = np.array([m["stable"] for m in ms], bool)
        n = len(ms)
        entry: dict[str, Any] = {
            "stable_fraction": float(np.mean(stable)) if n else math.nan,
            "settling_time_median": _median(ts),
            "settled_fraction": float(np.mean(np.isfinite(ts))) if n else math.nan,
            "residual_rms_median": _median(rr),
            "static_error_median": _median(np.array([m["static_error"] for m in ms], float)),
            "settling_times": ts.tolist(),
            "residual_rms": rr.tolist(),
        }
        if impact:
            ed = np.array([m["energy_decay"] for m in ms], float)
            entry["energy_decay_median"] = _median(ed)
            entry["energy_decays"] = ed.tolist()
            decay[name] = ed
        out["controllers"][name] = entry
    if "pd" in decay:
        for name, ed in decay.items():
            if name != "pd":
                out["controllers"][name]["faster_than_pd_fraction"] = faster_fraction(
                    ed, decay["pd"]
                )
    return out


__all__ = ["CONTROLLERS", "SCENARIOS", "SOURCES", "RobotCase", "draw_cases", "study"]
