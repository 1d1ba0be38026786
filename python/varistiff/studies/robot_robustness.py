"""Monte-Carlo robustness study of the robot controllers under model errors (issue 14.3,
docs/robustness.md "The multi-joint arms"): the single joint's study
(:mod:`varistiff.studies.robustness`) on a robot with a VSA in every joint.

Each case draws, with a seeded generator, per joint: the motor inertia J_theta,i and the
stiffness map of joint i scaled by U(0.7, 1.3), and the mass and inertia of link i scaled
by U(0.7, 1.3) (the plant's URDF; the controller keeps the nominal URDF and joints); per
case (the robot model has one dissipation for all joints): viscous and Coulomb friction on
motor and link and spring damping; Gaussian sensor noise and encoder quantisation on every
joint (one seeded stream); one control step of delay. Not drawn: the motor torque limit
(the robot plant has no limit of its own, the controller clamps to its model's). The
scenario is a move of every joint by :data:`STEP_SIZE` from a loaded configuration, or a
hard impact on :data:`IMPACT_JOINT` at rest.

This module is the robot's physics of the robustness study kind (how one case is
simulated and measured, :data:`PHYSICS`, registered in :mod:`varistiff.sweep.kinds`) and
its :func:`study`. The cases run through the sweep engine on the same code path as the
single joint's (:mod:`varistiff.sweep.robustness_kind`): in this process by default (a
chunk's cases on a few threads, the core releases the GIL), or on a Dask cluster.
"""

from __future__ import annotations

import functools
import json
import math
import os
import tempfile
import warnings
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from varistiff.errors import ParameterError, SimulationInterrupted, VaristiffError
from varistiff.files import joint_file
from varistiff.files.robot_file import looks_like_robot_file
from varistiff.model.joints import Joint
from varistiff.model.model_errors import (
    case_noise,
    check_sources,
    drawn_dissipation,
    perturbed_joint,
    restricted_dissipation,
    restricted_noise,
)
from varistiff.model.scenario import Dissipation, SensorNoise
from varistiff.results import metrics as M
from varistiff.sim.robot import (
    ROBOT_CONTROLLER_PROPERTIES,
    ROBOT_CONTROLLERS,
    SCHEDULED_ROBOT_CONTROLLERS,
    Robot,
    simulate_robot,
)
from varistiff.sim.robot import robot as load_robot
from varistiff.sim.sampled_loop import PoorlyDampedWarning
from varistiff.sweep import fields as F
from varistiff.sweep import kinds
from varistiff.sweep import robustness_kind as RK
from varistiff.sweep.robustness_kind import SCENARIOS
from varistiff.sweep.run import joint_of, urdf_file

#: The single joint study's plant model (the reduced model (6)-(7)).
MODEL = "reduced"
#: The study's robot controller kinds: every robot controller with feedback (the core's
#: kinds and properties, :data:`varistiff.robot.ROBOT_CONTROLLERS`).
CONTROLLER_KINDS: tuple[str, ...] = tuple(
    k for k in ROBOT_CONTROLLERS if ROBOT_CONTROLLER_PROPERTIES[k]["feedback"]
)


def _entries(designs: tuple[str, ...], extra: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The study's controller entries: each kind once, a scheduled kind once per design of
    ``designs`` (the first under the kind's name, the others as ``kind-design``), its
    keywords ``extra`` added."""
    out: dict[str, dict[str, Any]] = {}
    for k in CONTROLLER_KINDS:
        if k not in SCHEDULED_ROBOT_CONTROLLERS:
            out[k] = {"controller": k}
            continue
        for i, d in enumerate(designs):
            out[k if i == 0 else f"{k}-{d}"] = {"controller": k, "design": d, **extra}
    return out


#: The controllers compared: name -> keywords of :func:`varistiff.simulate` for a robot
#: (the scheduled kinds under both designs, continuous: "state-feedback" robust,
#: "state-feedback-paper", "modal", "modal-paper"; the others once).
CONTROLLERS: dict[str, dict[str, Any]] = _entries(("robust", "paper"), {"sampling_aware": False})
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
    return perturbed_joint(j, f"{j.name}-perturbed", stiffness, j_theta)


def restrict(c: RobotCase, sources: Any) -> RobotCase:
    """``c`` with only the error sources in ``sources`` (a subset of :data:`SOURCES`, or
    None for all) left on."""
    if sources is None:
        return c
    on = check_sources(sources, SOURCES)
    ones = tuple(1.0 for _ in c.link_factor)
    return replace(
        c,
        link_factor=c.link_factor if "inertia" in on else ones,
        j_theta_factor=c.j_theta_factor if "inertia" in on else ones,
        stiffness_factor=c.stiffness_factor if "stiffness" in on else ones,
        dissipation=restricted_dissipation(c.dissipation, on),
        noise=restricted_noise(c.noise, on),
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


def metrics(r, scenario: str) -> dict[str, float]:
    """``stable`` (completed, finite, the static error below half the step and the worst
    joint's oscillation about it in the last second below half the step (the impact: its
    peak excursion)), ``settling_time`` (the worst joint into 2 % of that scale about its
    final value, s), ``residual_rms`` (last second, every joint's deviation from its mean,
    rad), ``static_error`` (the worst joint's mean error in the last second, rad) and, for
    the impact, ``energy_decay`` (time to 5 % of the peak energy, s)."""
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
        out["residual_rms"] = M.deviation_rms(e, axis=1)
    if stable:
        out["settling_time"] = M.settling_after(t, dev, t_from, 0.02 * scale)
        if scenario == "impact":
            out["energy_decay"] = M.energy_decay_time(r, IMPACT_T0)
    return out


def simulate_case(
    nominal: Robot,
    c: RobotCase,
    ctrl: dict[str, Any],
    preset: float,
    scenario: str,
    workdir: Path,
    k: int,
    control: Any = None,
):
    """The run (a :class:`~varistiff.RobotResult`) of one case under one controller
    (measured by :func:`metrics`). ``k`` names the case's URDF file in ``workdir``;
    ``control`` (a RunControl) can cancel the run. The caller ignores the sampled-damping
    warning (a study compares designs on purpose) around its whole thread pool."""
    urdf = scaled_urdf(nominal.urdf, c.link_factor, workdir / f"case{k}.urdf")
    joints = [
        _plant_joint(j, a, b)
        for j, a, b in zip(nominal.joints, c.j_theta_factor, c.stiffness_factor, strict=True)
    ]
    plant = Robot(urdf, joints=joints)
    q0 = start_configuration(nominal.n)
    kw: dict[str, Any] = dict(
        preset=preset,
        q0=q0,
        model=MODEL,
        dissipation=c.dissipation,
        noise=c.noise,
        delay_steps=c.delay_steps,
        controller_robot=nominal,
        control=control,
        **ctrl,
    )
    if scenario == "impact":
        kw.update(
            reference="hold",
            duration=IMPACT_DURATION,
            impact_time=IMPACT_T0,
            impact=(IMPACT_JOINT, IMPACT_AMPLITUDE, IMPACT_WIDTH),
        )
    else:
        kw.update(
            reference="step",
            amplitude=STEP_SIZE,
            t0=STEP_T0,
            move_duration=STEP_DURATION,
            duration=DURATION,
        )
    return simulate_robot(plant, **kw)


def _robot(name: Any) -> Robot:
    """A built-in robot or URDF (every joint :data:`JOINTS`), or a robot file (its joints)."""
    if looks_like_robot_file(name):
        return load_robot(name)
    return load_robot(name, joints=JOINTS)


def design_controllers(design: str | None) -> dict[str, dict[str, Any]]:
    """The controllers of ``varistiff robustness --robot --design``: "robust" or "paper"
    one design of the scheduled controllers beside the others; None or "both" both
    designs as separate entries (:data:`CONTROLLERS`)."""
    if design not in ("robust", "paper"):
        return dict(CONTROLLERS)
    return _entries((design,), {})


@functools.lru_cache(maxsize=8)
def _nominal(urdf_text: str, joints_json: str) -> Robot:
    tables = json.loads(joints_json)  # one joint's tables (every joint), or one per joint
    joints = joint_of(tables) if isinstance(tables, dict) else [joint_of(t) for t in tables]
    return Robot(urdf_file(urdf_text), joints=joints)


def nominal_robot(study) -> Robot:
    """The nominal robot of a robustness study (built once per worker and study): its
    URDF text, and its joints (the options' per-joint tables, or the study's joint in
    every joint)."""
    tables = list(study.robustness.joints) or study.joint_tables
    return _nominal(study.robot_urdf, json.dumps(tables, sort_keys=True))


@functools.lru_cache(maxsize=8)
def _draws(n: int, n_joints: int, seed: int, sources: tuple[str, ...] | None) -> list:
    return [restrict(c, sources) for c in draw_cases(n, n_joints, seed)]


def _threads() -> int:
    try:
        return max(1, int(os.environ.get("RAYON_NUM_THREADS", "")))
    except ValueError:
        return os.cpu_count() or 1


_NAN_METRICS = ("stable", "settling_time", "residual_rms", "static_error", "energy_decay")


@dataclass(frozen=True)
class RobotPhysics:
    """How a robustness case of a robot is simulated and measured (the physics of
    :mod:`varistiff.sweep.robustness_kind` on a robot): each case one
    :func:`simulate_robot` (:func:`simulate_case`), a chunk's cases on the core's
    threads (``RAYON_NUM_THREADS``, default every core, as the joint's batch; a Dask
    LocalCluster's worker gets its share of the cores), measured by :func:`metrics`."""

    controllers = CONTROLLERS
    sources = SOURCES
    extra_metrics: tuple[str, ...] = ("static_error",)
    controller_fields = {
        "controller": F.Field("str", choices=CONTROLLER_KINDS),
        "design": F.Field("str", choices=("robust", "paper")),
        "sampling_aware": F.Field("bool"),
    }
    controller_kind_key = "controller"
    controller_kinds = CONTROLLER_KINDS

    def duration(self, scenario: str) -> float:
        """Simulated seconds of one case."""
        return IMPACT_DURATION if scenario == "impact" else DURATION

    def named_controller(self, name: str) -> dict[str, Any]:
        """The keywords of a study file's ``name = "<one of CONTROLLERS>"`` entry."""
        return dict(CONTROLLERS[name])

    def run_cases(self, study, cases, control=None):
        """(:class:`~varistiff.sweep.robustness_kind.Outcome` or None (not finished) per
        case, interrupted) of the study's ``cases``; a case whose run raises records its
        error."""
        opts = study.robustness
        nominal = nominal_robot(study)
        draws = _draws(study.draws, nominal.n, study.seed, opts.sources)
        ctrls = dict(opts.controllers)
        # the filter for every thread of the pool (each thread's own catch_warnings
        # would restore the filters of another one's start while it runs)
        with (
            warnings.catch_warnings(),
            tempfile.TemporaryDirectory(prefix="varistiff-robot-study-") as tmp,
        ):
            warnings.simplefilter("ignore", PoorlyDampedWarning)
            with ThreadPoolExecutor(max_workers=max(1, min(_threads(), len(cases)))) as pool:
                # each case its own URDF file: two controllers of a draw run at once
                futures = [
                    pool.submit(
                        simulate_case,
                        nominal,
                        draws[c.values["draw"]],
                        ctrls[c.values["controller"]],
                        float(opts.preset),
                        opts.scenario,
                        Path(tmp),
                        c.case_id,
                        control,
                    )
                    for c in cases
                ]
                return collect_outcomes(
                    futures,
                    _NAN_METRICS,
                    lambda r: RK.Outcome(
                        metrics(r, opts.scenario), bool(r.completed), r.error, result=r
                    ),
                )


def collect_outcomes(futures, nan_metrics, outcome) -> tuple[list, bool]:
    """(outcome per future, in order, and whether any was interrupted) of a pool's cases:
    ``outcome(result)`` for a finished one, None for an interrupted one, and a failed
    :class:`~varistiff.sweep.robustness_kind.Outcome` (``nan_metrics`` NaN) naming the
    error of one whose run raised."""
    outcomes: list = []
    stopped = False
    for f in futures:
        try:
            r = f.result()
        except SimulationInterrupted:
            outcomes.append(None)
            stopped = True
            continue
        except VaristiffError as exc:
            nan = dict.fromkeys(nan_metrics, math.nan)
            outcomes.append(
                RK.Outcome({**nan, "stable": False}, False, str(exc), type(exc).__name__)
            )
            continue
        outcomes.append(outcome(r))
    return outcomes, stopped


#: The robot's physics, registered for the robustness kind.
PHYSICS = RobotPhysics()
kinds.register_physics(RK.KIND, "robot", PHYSICS)


def robot_study_of(nominal: Robot, n_cases: int, seed: int, options: RK.Options):
    """The robustness study (:func:`varistiff.sweep.robustness_kind.study_of`) of
    ``nominal``: its URDF text and joints travel with the study (a Dask worker needs no
    access to the files)."""
    urdf = Path(nominal.urdf).read_text(encoding="utf-8")
    tables = [joint_file.to_dict(j) for j in nominal.joints]
    options = replace(options, system="robot", joints=tuple(tables))
    return RK.study_of("robot", nominal.name, tables[0], n_cases, seed, options, urdf)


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
    progress: Any = None,
    control: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
    cases_file: str | Path | None = None,
    reactions: Any = None,
    errors: str | None = None,
    contact: str | None = None,
    band: tuple[float, float] | None = None,
) -> dict[str, Any]:
    """Runs the robot study: per controller ``stable_fraction``, ``settling_time_median``,
    ``settled_fraction``, ``residual_rms_median``, ``static_error_median`` (and the
    per-case values; the impact adds ``energy_decay_median`` and
    ``faster_than_pd_fraction``, the share of cases decaying at least 2x faster than motor
    PD). robot: a built-in robot name, a URDF (every joint :data:`JOINTS`), a robot file,
    or a :class:`Robot`; n_cases in [0, 100000]; seed in [0, 2^32 - 1]; preset a fraction
    in [0, 1]; scenario "step", "impact" or "collision" (as the joint's,
    :func:`varistiff.studies.robustness.study`, with ``reactions``, ``errors``, ``contact`` and
    ``band``: ``collision`` and
    ``reactions`` instead of ``controllers``); sources the error sources left on
    (:data:`SOURCES`; None: all); controllers name -> keywords (None: :data:`CONTROLLERS`;
    the collision scenario: one, default motor PD);
    threads in [1, 64] (kept for callers of the earlier API: a chunk's cases now run on
    the core's threads, see :class:`RobotPhysics`).

    The cases run as the robustness study kind of the sweep engine, on the single joint's
    code path (:func:`varistiff.sweep.robustness_kind.run_study`): in this process by
    default, or on Dask with ``workers`` (a LocalCluster of that many processes) or
    ``scheduler`` (``tcp://HOST:PORT``); the result is the same. progress: None (a bar on
    a terminal), False, or a callable ``(done, total)`` of cases. Ctrl-C (or
    ``control.cancel()``) raises :class:`~varistiff.errors.SimulationInterrupted` whose
    ``result`` is the study over the cases that finished (``"partial": True``, each
    controller's ``cases_finished``; the draws run draw by draw, every controller of a
    draw together). cases_file: also write the finished cases, one row per case and
    controller, to this Parquet file (the columns of ``varistiff sweep``'s
    cases.parquet), also when interrupted."""
    RK.check_study_args(n_cases, seed)
    RK.check_options(preset, scenario)
    if not (isinstance(threads, int) and 1 <= threads <= 64):
        raise ParameterError(f"threads = {threads!r} must be an integer in [1, 64]", "threads")
    if sources is not None:
        check_sources(sources, SOURCES)
    nominal = robot if isinstance(robot, Robot) else _robot(robot)
    collision = scenario == "collision"
    ctrls = dict(CONTROLLERS if controllers is None and not collision else controllers or {})
    options = RK.Options(
        scenario=scenario,
        preset=float(preset),
        controllers=tuple(ctrls.items()),
        sources=None if sources is None else tuple(sorted(set(sources))),
        system="robot",
        **({"reactions": RK.check_reactions(reactions)} if reactions is not None else {}),
        **({"errors": errors} if errors is not None else {}),
        **({"contact": contact} if contact is not None else {}),
        **({"band": band} if band is not None else {}),
    )
    sweep = robot_study_of(nominal, n_cases, seed, options)
    head: dict[str, Any] = {
        "robot": nominal.name,
        "joints": [j.name for j in nominal.joints],
        "cases": n_cases,
        "seed": seed,
        "preset": preset,
        "scenario": scenario,
        "sources": sorted(SOURCES if sources is None else set(sources)),
    }
    return RK.run_study(
        sweep,
        head,
        workers=workers,
        scheduler=scheduler,
        control=control,
        progress=progress,
        cases_file=cases_file,
    )


__all__ = [
    "CONTROLLERS",
    "PHYSICS",
    "SCENARIOS",
    "SOURCES",
    "RobotCase",
    "design_controllers",
    "draw_cases",
    "study",
]
