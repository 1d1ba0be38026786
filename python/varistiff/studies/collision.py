"""The collision study (docs/safety.md, "The study"): ``varistiff robustness ...
--scenario collision``, the physics of the robustness study kind's collision scenario
for a single joint (as the one-link robot, :func:`varistiff.one_link_robot`) and for a
robot, registered in :mod:`varistiff.sweep.kinds`.

The case axis. A study has ``draws`` drawn sets of model errors times the reactions of
:data:`varistiff.model.observer.REACTIONS` (or the options' subset): the case with id
``k * draws + i`` is draw ``i`` under reaction ``k``, and cases.parquet's ``controller``
column holds the reaction. The controller is one (default motor PD, :data:`CONTROLLER`).

The model errors (the options' ``errors``): ``"testbed"`` (the default) draws a test
bench per draw and joint (:func:`testbeds`: :class:`varistiff.TestBed`'s mismatch of
J_theta, J_q and the torque map within its tolerances, its friction, quantised noisy
encoders, one step of delay and the full model as the plant), as the Rust study of
docs/safety.md; ``"robustness"`` takes the other scenarios' draws
(:func:`varistiff.studies.robustness.draw_cases` for a joint,
:func:`varistiff.studies.robot_robustness.draw_cases` for a robot: inertias and the stiffness map
+-30 %, drawn friction, the reduced model), with their ``sources``.

One case (draw i, reaction r) runs, on the drawn plant with the nominal model in the
controller and the observer (gain :data:`GAIN`):

1. the impact run: a move of every joint by :data:`MOVE` rad in :data:`MOVE_TIME` s from
   :data:`MOVE_T0` s at the study's preset, and a smooth (1 - cos) torque pulse of peak
   ``AMPLITUDES[i % 7]`` N m, :data:`WIDTH` s long, of random sign at a random start in
   :data:`IMPACT_WINDOW` s on a random joint (drawn from the study's seed and i, the same
   for every reaction), with reaction r. Its threshold is automatic (the core's rule,
   docs/safety.md) from a collision-free calibration run of the same move with another
   noise seed;
2. the collision-free run: a move at one of :data:`FREE_MOTIONS` (move time, preset;
   ``FREE_MOTIONS[i % 6]``) for :data:`FREE_DURATION` s with yet another noise seed (one
   per reaction), at the threshold of its own calibration run (a third noise seed).

With the options' ``contact = "wall"`` the impact is a wall instead (:func:`draw_wall`):
a one-sided spring-damper of stiffness ``WALL_STIFFNESS[i % 4]`` N m/rad (its amplitude
axis) across the drawn joint's path, at a drawn fraction :data:`WALL_AT` of the move, so
the link runs into it and the motor keeps pressing: the clamping contact. The contact
starts at the first sample of non-zero wall torque (``collision.contact_start``).

The detection of the impact run is the same under every reaction (a reaction acts only
from the step after it); the statistics take it from each draw's first finished reaction.
Each joint's threshold is its own (the calibration's per-joint thresholds); the options'
``band`` band-passes the residual of every run (calibrations included).
"""

from __future__ import annotations

import math
import tempfile
import threading
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from varistiff.errors import (
    ParameterError,
    SimulationError,
    VaristiffError,
)
from varistiff.model.observer import DEFAULT_GAIN, REACTIONS, Observer
from varistiff.model.scenario import SensorNoise, Wall
from varistiff.sim.robot import Robot, one_link_robot, simulate_robot
from varistiff.sim.sampled_loop import PoorlyDampedWarning
from varistiff.sim.testbed import TestBed
from varistiff.studies import robot_robustness as RR
from varistiff.studies import robustness as RB
from varistiff.sweep import kinds
from varistiff.sweep import robustness_kind as RK
from varistiff.sweep.run import joint_of

#: The kind key of the collision scenario's physics in :mod:`varistiff.sweep.kinds`.
KIND = RK.COLLISION_KIND
#: Peak torques of the impacts (N m): draw i gets ``AMPLITUDES[i % len(AMPLITUDES)]``.
AMPLITUDES = (1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 50.0)
#: Width of the smooth impact pulse (s).
WIDTH = 0.02
#: The impact run's move: every joint by MOVE (rad) in MOVE_TIME (s) from MOVE_T0 (s),
#: DURATION (s) in all; the impact starts uniformly in IMPACT_WINDOW (s).
MOVE, MOVE_T0, MOVE_TIME, DURATION = 0.6, 1.0, 1.0, 2.2
IMPACT_WINDOW = (1.1, 1.8)
#: The collision-free moves (move time s, preset fraction): draw i runs
#: ``FREE_MOTIONS[i % len(FREE_MOTIONS)]``, FREE_DURATION (s) long (the move from MOVE_T0).
FREE_MOTIONS = ((0.4, 0.3), (0.4, 1.0), (1.0, 0.3), (1.0, 1.0), (2.5, 0.3), (2.5, 1.0))
FREE_DURATION = 4.0
#: The wall contact: stiffness (N m/rad) of draw i ``WALL_STIFFNESS[i % 4]``, contact
#: damping WALL_DAMPING (N m s/rad), its position q0 + u MOVE with u uniform in WALL_AT.
WALL_STIFFNESS = (300.0, 1e3, 3e3, 1e4)
WALL_DAMPING = 5.0
WALL_AT = (0.3, 0.7)
#: The window at the end of the impact run over which ``clamp_torque`` is taken (s).
CLAMP_WINDOW = 0.5
#: The observer gain K_O (1/s).
GAIN = DEFAULT_GAIN
#: The controller of the study (name -> the system's spec): motor PD, as docs/safety.md.
CONTROLLER = "pd"
#: The share of cases an impact must be detected in to count as "detected" (-).
DETECTED_SHARE = 0.99
#: The columns of a case (cases.parquet): ``stable`` (both runs completed, the impact
#: run finite), ``impact_amplitude`` (N m, peak), ``impact_sign``, ``impact_joint`` (from 1),
#: ``impact_time`` (s; a wall's: its contact start, nan if never touched), ``threshold``
#: (N m, the impact joint's), ``detected`` (1: at or after the impact's
#: start, on its joint, with its sign), ``delay`` (s after the start; nan if not),
#: ``peak_spring_torque`` (N m, the impact joint's largest |tau| from the detection on),
#: ``link_excursion`` (rad, the largest |q - q(t_detect)| of that joint from then on, as
#: docs/safety.md's reactions table), ``path_deviation`` (rad, the largest |q - q_d| from
#: then on: the distance from the planned path), ``clamp_torque`` (N m, the impact
#: joint's largest |tau| over the impact run's last CLAMP_WINDOW s: what a wall still
#: holds; detected cases only, as the three before), ``false_positives`` (detections in the
#: collision-free run: 0 or 1), ``free_seconds`` (s) and ``free_peak_ratio`` (the largest
#: |r_i| / threshold_i of the collision-free run after the band-pass, -). A wall's
#: ``impact_amplitude`` is its stiffness (N m/rad) and its sign -1 (it pushes back).
METRICS = (
    "stable",
    "impact_amplitude",
    "impact_sign",
    "impact_joint",
    "impact_time",
    "threshold",
    "detected",
    "delay",
    "peak_spring_torque",
    "link_excursion",
    "path_deviation",
    "clamp_torque",
    "false_positives",
    "free_seconds",
    "free_peak_ratio",
)
#: The controller kinds of a joint's study entry (its ``kind``), each run as the robots'
#: controller of that name on the one-link robot.
JOINT_KINDS: tuple[str, ...] = tuple(k for k in RB.CONTROLLERS if k in RR.CONTROLLER_KINDS)


@dataclass(frozen=True)
class Impact:
    """The impact of one draw: ``joint`` (from 1), ``amplitude`` (N m, signed; a wall's
    stiffness N m/rad, negative: it pushes back) and start ``t0`` (s; a wall's: nan, its
    contact start comes from the run). ``wall``: the wall's position (rad), None for a
    pulse."""

    joint: int
    amplitude: float
    t0: float
    wall: float | None = None

    def keywords(self) -> dict[str, Any]:
        """The :func:`simulate_robot` keywords of this impact."""
        if self.wall is None:
            return {"impact": (self.joint, self.amplitude, WIDTH), "impact_time": self.t0}
        wall = Wall(q_wall=self.wall, stiffness=abs(self.amplitude), damping=WALL_DAMPING,
                    side=1.0)  # fmt: skip
        return {"disturbance": {self.joint: wall}}


def draw_impact(seed: int, draw: int, n_joints: int) -> Impact:
    """The impact of draw ``draw`` of a study seeded ``seed`` on a system of ``n_joints``
    joints: the amplitude ``AMPLITUDES[draw % 7]``, sign, start and joint drawn."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, draw, 0xC0111]))
    t0 = float(rng.uniform(*IMPACT_WINDOW))
    sign = -1.0 if rng.uniform() < 0.5 else 1.0
    joint = int(rng.integers(1, n_joints, endpoint=True))
    return Impact(joint, sign * AMPLITUDES[draw % len(AMPLITUDES)], t0)


def draw_wall(seed: int, draw: int, q0: list[float]) -> Impact:
    """The wall of draw ``draw`` of a study seeded ``seed`` on a system starting at ``q0``
    (each joint moves by +MOVE): stiffness ``WALL_STIFFNESS[draw % 4]``, on a drawn joint
    at q0 + u MOVE (u uniform in :data:`WALL_AT`), blocking q beyond it."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, draw, 0x3A11]))
    u = float(rng.uniform(*WALL_AT))
    joint = int(rng.integers(1, len(q0), endpoint=True))
    k = WALL_STIFFNESS[draw % len(WALL_STIFFNESS)]
    return Impact(joint, -k, math.nan, q0[joint - 1] + u * MOVE)


def testbeds(seed: int, draw: int, n_joints: int) -> list[TestBed]:
    """The test benches of draw ``draw`` of a study seeded ``seed``, one per joint
    (:class:`varistiff.TestBed` with its default settings and its own seed: its drawn
    J_theta, J_q and torque-map mismatch; its friction and damping, sensors, delay and
    full-model plant). A robot takes its dissipation, sensors and delay from the first."""
    return [
        TestBed(seed=int(np.random.SeedSequence([seed, draw, k, 0x7E57]).generate_state(1)[0]))
        for k in range(n_joints)
    ]


def _seed(noise: SensorNoise, *path: int) -> int:
    """Another noise seed for the run ``path`` of a case whose own seed is noise's."""
    return int(np.random.SeedSequence([noise.seed, *path]).generate_state(1)[0])


def _reseeded(noise: SensorNoise, seed: int) -> SensorNoise:
    return SensorNoise(**{**noise.to_dict(), "seed": seed})


@dataclass(frozen=True)
class _Setup:
    """What every run of one case shares: the plant, the keywords of
    :func:`simulate_robot` (model errors, the nominal model, the controller), the case's
    noise and the start configuration."""

    plant: Robot
    kw: dict[str, Any]
    noise: SensorNoise
    q0: list[float]


def _motion(s: _Setup, preset: float, move_time: float, duration: float) -> dict[str, Any]:
    return dict(
        s.kw,
        preset=preset,
        q0=s.q0,
        q1=[q + MOVE for q in s.q0],
        reference="step",
        t0=MOVE_T0,
        move_duration=move_time,
        duration=duration,
    )


# thresholds of calibration runs, by (study digest, draw, run): the same in every chunk;
# a key's lock makes the reactions of a draw running at once share one calibration
_THRESHOLDS: dict[tuple[str, int, str], list[float]] = {}
_KEY_LOCKS: dict[tuple[str, int, str], threading.Lock] = {}
_LOCK = threading.Lock()


def _threshold(
    key: tuple[str, int, str], s: _Setup, motion: dict[str, Any], seed: int, band=None
) -> list[float]:
    """The automatic thresholds (N m, per joint) of a collision-free calibration run of
    ``motion`` with noise seed ``seed`` and the observer's ``band``: the core's rule
    (docs/safety.md) on it."""
    with _LOCK:
        if len(_THRESHOLDS) > 4096:
            _THRESHOLDS.clear()
            _KEY_LOCKS.clear()
        lock = _KEY_LOCKS.setdefault(key, threading.Lock())
    with lock:
        if key in _THRESHOLDS:
            return _THRESHOLDS[key]
        r = simulate_robot(
            s.plant,
            **motion,
            noise=_reseeded(s.noise, seed),
            observer=Observer(GAIN, "auto", band),
            log_every=int(round(motion["duration"] * 1000.0)),  # only its summary is used
        )
        if r.error is not None:
            raise SimulationError(f"calibration run: {r.error}")
        thr = [float(x) for x in r.params["collision"]["threshold"]]
        _THRESHOLDS[key] = thr
    return thr


def _after(t: np.ndarray, t_from: float) -> np.ndarray:
    return np.asarray(t) >= t_from - 1e-12


def measure(imp, free, impact: Impact, threshold, free_threshold=None) -> dict:
    """The metrics (:data:`METRICS`) of one case from its impact run ``imp`` and
    collision-free run ``free`` (RobotResults with the observer's columns); ``threshold``:
    the impact run's, per joint (or one number); ``free_threshold`` is not used (the
    free run's detector gives its |r_i| / threshold_i)."""
    nan = math.nan
    c = imp.params["collision"] or {}
    t = np.asarray(imp["t"])
    j = impact.joint
    t0 = impact.t0
    if impact.wall is not None:  # the wall's contact starts where the run touched it
        t0 = nan if c.get("contact_start") is None else float(c["contact_start"])
    finite = bool(len(t) and np.all(np.isfinite(imp[f"q_{j}"])))
    sign = math.copysign(1.0, impact.amplitude)
    hit = bool(
        c.get("detected")
        and c["t_detect"] >= t0 - 1e-12
        and c["joint"] == j
        and c["sign"] == sign
    )
    thr = threshold if np.isscalar(threshold) else threshold[j - 1]
    out = {
        "stable": bool(imp.completed and finite and free.completed),
        "impact_amplitude": abs(impact.amplitude),
        "impact_sign": sign,
        "impact_joint": float(j),
        "impact_time": t0,
        "threshold": float(thr),
        "detected": 1.0 if hit else 0.0,
        "delay": float(c["t_detect"] - t0) if hit else nan,
        "peak_spring_torque": nan,
        "link_excursion": nan,
        "path_deviation": nan,
        "clamp_torque": nan,
    }
    if hit and finite:
        late = t >= t[-1] - CLAMP_WINDOW - 1e-12
        out["clamp_torque"] = float(np.max(np.abs(np.asarray(imp[f"tau_{j}"])[late])))
    if hit and finite:
        after = _after(t, c["t_detect"])
        q, q_d = np.asarray(imp[f"q_{j}"])[after], np.asarray(imp[f"q_d_{j}"])[after]
        out["peak_spring_torque"] = float(np.max(np.abs(np.asarray(imp[f"tau_{j}"])[after])))
        out["link_excursion"] = float(np.max(np.abs(q - q[0])))
        out["path_deviation"] = float(np.max(np.abs(q - q_d)))
    fc = free.params["collision"] or {}
    tf = np.asarray(free["t"])
    ratio = float(fc["peak_ratio"]) if len(tf) and "peak_ratio" in fc else nan
    out.update(
        false_positives=1.0 if fc.get("detected") else 0.0,
        free_seconds=float(tf[-1]) if len(tf) else 0.0,
        free_peak_ratio=ratio,
    )
    return out


def _controller(system: str, spec: dict[str, Any]) -> dict[str, Any]:
    """The :func:`simulate_robot` keywords of the study's controller entry: a robot's
    keywords as they are; a joint's ``kind`` (and ``design``) as the robots' controller
    of that name (the joint runs as the one-link robot)."""
    if system == "robot":
        return dict(spec)
    other = sorted(set(spec) - {"kind", "design"})
    if other:
        raise ParameterError(
            f"controller field {other[0]!r} is not available in the collision scenario "
            "(the joint runs as the one-link robot): give kind and design only",
            f"controllers.{other[0]}",
        )
    kind = spec.get("kind", CONTROLLER)
    if kind not in JOINT_KINDS:
        raise ParameterError(
            f"controller kind = {kind!r} is not available in the collision scenario: "
            f"valid are {', '.join(JOINT_KINDS)}",
            "controllers.kind",
        )
    out: dict[str, Any] = {"controller": kind}
    if "design" in spec:
        out["design"] = spec["design"]
    return out


class CollisionPhysics:
    """How a collision case is simulated and measured on ``system`` ("joint" or
    "robot"): each case its calibration runs (shared by the reactions of a draw in one
    process), its impact run and its collision-free run (:func:`simulate_robot`), a
    chunk's cases on the core's threads, measured by :func:`measure`."""

    extra_metrics: tuple[str, ...] = ()

    def __init__(self, system: str) -> None:
        self.system = system
        base = RB.PHYSICS if system == "joint" else RR.PHYSICS
        self.base = base
        self.sources = base.sources
        self.controller_fields = base.controller_fields
        self.controller_kind_key = base.controller_kind_key
        self.controller_kinds = base.controller_kinds
        self.controllers = {CONTROLLER: base.named_controller(CONTROLLER)}

    metrics = METRICS

    def duration(self, scenario: str) -> float:
        """Simulated seconds of one case: its two runs and its share (one reaction of
        :data:`REACTIONS`) of the draw's two calibration runs (each a calibration and a
        run in the core)."""
        return DURATION + FREE_DURATION + 4.0 * (DURATION + FREE_DURATION) / len(REACTIONS)

    def named_controller(self, name: str) -> Any:
        """The controller of a study file's ``name = "kind"`` entry."""
        return self.base.named_controller(name)

    def _nominal_and_draws(self, study, tmp: Path):
        opts = study.robustness
        testbed = opts.errors == "testbed"
        if self.system == "joint":
            joint = joint_of(study.joint_tables)
            nominal = one_link_robot(joint, tmp / "nominal.urdf")
            draws = None if testbed else RB._draws(study.draws, study.seed, opts.sources)
            return nominal, joint, draws
        nominal = RR.nominal_robot(study)
        draws = None if testbed else RR._draws(study.draws, nominal.n, study.seed, opts.sources)
        return nominal, None, draws

    def _testbed_setup(self, study, nominal: Robot, joint, i: int, ctrl, tmp, k, control):
        """The case of draw ``i`` on the test bed (:func:`testbeds`)."""
        beds = testbeds(study.seed, i, nominal.n)
        first = joint if self.system == "joint" else nominal.joints[0]
        if self.system == "joint":
            plant = one_link_robot(beds[0].plant(joint), tmp / f"case{k}.urdf")
            q0 = [0.0]
        else:
            factors = tuple(b.factors()["J_q"] for b in beds)
            urdf = RR.scaled_urdf(nominal.urdf, factors, tmp / f"case{k}.urdf")
            joints = [b.plant(j) for b, j in zip(beds, nominal.joints, strict=True)]
            plant = Robot(urdf, joints=joints)
            q0 = RR.start_configuration(nominal.n)
        kw = dict(
            model=beds[0].model,
            dissipation=beds[0].dissipation(first),
            delay_steps=beds[0].delay_steps,
            controller_robot=nominal,
            control=control,
            **ctrl,
        )
        return _Setup(plant, kw, beds[0].noise(first), q0)

    def _setup(self, nominal: Robot, joint, c, ctrl: dict, tmp: Path, k: int, control) -> _Setup:
        if self.system == "joint":
            plant = one_link_robot(RB._plant(joint, c), tmp / f"case{k}.urdf")
            q0 = [0.0]
        else:
            urdf = RR.scaled_urdf(nominal.urdf, c.link_factor, tmp / f"case{k}.urdf")
            joints = [
                RR._plant_joint(j, a, b)
                for j, a, b in zip(
                    nominal.joints, c.j_theta_factor, c.stiffness_factor, strict=True
                )
            ]
            plant = Robot(urdf, joints=joints)
            q0 = RR.start_configuration(nominal.n)
        kw = dict(
            model=RB.MODEL if self.system == "joint" else RR.MODEL,
            dissipation=c.dissipation,
            delay_steps=c.delay_steps,
            controller_robot=nominal,
            control=control,
            **ctrl,
        )
        return _Setup(plant, kw, c.noise, q0)

    def run_case(self, study, setup: _Setup, draw: int, reaction: str, digest: str) -> dict:
        """The metrics of draw ``draw`` under ``reaction`` (:func:`measure`) and the
        error of its runs (None: none)."""
        opts = study.robustness
        band = opts.band
        if opts.contact == "wall":
            impact = draw_wall(study.seed, draw, setup.q0)
        else:
            impact = draw_impact(study.seed, draw, setup.plant.n)
        move = _motion(setup, float(opts.preset), MOVE_TIME, DURATION)
        thr = _threshold((digest, draw, "impact"), setup, move, _seed(setup.noise, 1), band)
        imp = simulate_robot(
            setup.plant,
            **move,
            noise=setup.noise,
            **impact.keywords(),
            observer=Observer(GAIN, thr, band),
            reaction=reaction,
        )
        move_time, preset = FREE_MOTIONS[draw % len(FREE_MOTIONS)]
        free_move = _motion(setup, preset, move_time, FREE_DURATION)
        free_key = (digest, draw, "free")
        free_thr = _threshold(free_key, setup, free_move, _seed(setup.noise, 2), band)
        k = opts.names.index(reaction)
        free = simulate_robot(
            setup.plant,
            **free_move,
            noise=_reseeded(setup.noise, _seed(setup.noise, 3, k)),
            observer=Observer(GAIN, free_thr, band),
            reaction=reaction,
        )
        return measure(imp, free, impact, thr, free_thr), imp.error or free.error

    def run_cases(self, study, cases, control=None):
        """(:class:`~varistiff.sweep.robustness_kind.Outcome` or None (not finished) per
        case, interrupted) of the study's ``cases``; a case whose run raises records its
        error."""
        opts = study.robustness
        digest = study.digest()
        ctrl = _controller(self.system, dict(opts.controllers)[opts.controllers[0][0]])
        with (
            warnings.catch_warnings(),
            tempfile.TemporaryDirectory(prefix="varistiff-collision-") as tmpdir,
        ):
            warnings.simplefilter("ignore", PoorlyDampedWarning)
            tmp = Path(tmpdir)
            nominal, joint, draws = self._nominal_and_draws(study, tmp)

            def one(case):
                i, k = case.values["draw"], case.case_id
                if draws is None:
                    s = self._testbed_setup(study, nominal, joint, i, ctrl, tmp, k, control)
                else:
                    s = self._setup(nominal, joint, draws[i], ctrl, tmp, k, control)
                return self.run_case(study, s, i, case.values["controller"], digest)

            with ThreadPoolExecutor(max_workers=max(1, min(RR._threads(), len(cases)))) as pool:
                futures = [pool.submit(one, c) for c in cases]
                return RR.collect_outcomes(
                    futures, METRICS, lambda r: RK.Outcome(r[0], bool(r[0]["stable"]), r[1])
                )

    def summary(self, rows: list[dict], study, partial: bool = False) -> dict[str, Any]:
        """The study's figures from its case rows (:func:`summarise`)."""
        opts = study.robustness
        return summarise(rows, opts.names, partial, contact=opts.contact, band=opts.band)


def _finite(x) -> np.ndarray:
    a = np.asarray(x, float)
    return a[np.isfinite(a)]


def _stat(x, how) -> float | None:
    a = _finite(x)
    return float(how(a)) if len(a) else None


def summarise(
    rows: list[dict],
    reactions: list[str],
    partial: bool = False,
    contact: str = "pulse",
    band: tuple[float, float] | None = None,
) -> dict[str, Any]:
    """The collision study's figures from its case rows (dicts of cases.parquet's
    columns): under ``collision``, per impact amplitude the cases, the detected fraction
    and the delay's median and worst (s, over the detected), the same delays over every
    amplitude, ``smallest_detected`` (N m: the smallest amplitude from which on every
    amplitude is detected in at least :data:`DETECTED_SHARE` of its cases; None if
    none), the median threshold, and the false positives, seconds and false positives per
    hour of collision-free motion with the largest |r| / threshold seen there; under
    ``reactions``, per reaction over its detected cases the median and worst peak spring
    torque (N m), link excursion and path deviation (rad) and clamp torque (N m), and the
    medians of the peak spring torque and the clamp torque over ``none``'s in the same
    draw (when ``none`` is a reaction). ``contact`` and ``band``: the study's (recorded;
    a wall's amplitudes are its stiffnesses, N m/rad). Each
    draw's detection is its first finished reaction's (the same under every reaction). A
    case whose configuration failed (an error other than a run's SimulationError) raises
    it as a VaristiffError."""
    rows = sorted(rows, key=lambda r: r["case_id"])
    for r in rows:
        cls = r.get("error_class")
        if isinstance(cls, str) and cls != "SimulationError":
            raise VaristiffError(f"collision case {r['case_id']}: {r['error']}")
    by_draw: dict[int, dict] = {}
    for r in rows:
        by_draw.setdefault(int(r["draw"]), r)
    first = [by_draw[d] for d in sorted(by_draw)]
    amps: dict[str, Any] = {}
    for a in sorted({r["impact_amplitude"] for r in first if np.isfinite(r["impact_amplitude"])}):
        mine = [r for r in first if r["impact_amplitude"] == a]
        delays = [r["delay"] for r in mine if r["detected"] == 1.0]
        amps[f"{a:g}"] = {
            "amplitude": a,
            "cases": len(mine),
            "detected_fraction": float(np.mean([r["detected"] == 1.0 for r in mine])),
            "delay_median": _stat(delays, np.median),
            "delay_worst": _stat(delays, np.max),
        }
    smallest = None
    for v in sorted(amps.values(), key=lambda v: -v["amplitude"]):
        if v["detected_fraction"] < DETECTED_SHARE:
            break
        smallest = v["amplitude"]
    delays = [r["delay"] for r in first if r["detected"] == 1.0]
    fp = float(np.nansum([r["false_positives"] for r in rows]))
    seconds = float(np.nansum([r["free_seconds"] for r in rows]))
    collision = {
        **describe(),
        "contact": contact,
        "band": None if band is None else list(band),
        "draws": len(first),
        "amplitudes": amps,
        "delay_median": _stat(delays, np.median),
        "delay_worst": _stat(delays, np.max),
        "smallest_detected": smallest,
        "threshold_median": _stat([r["threshold"] for r in first], np.median),
        "false_positives": fp,
        "free_seconds": seconds,
        "false_positives_per_hour": fp * 3600.0 / seconds if seconds > 0 else None,
        "free_peak_ratio_max": _stat([r["free_peak_ratio"] for r in rows], np.max),
    }
    none = {int(r["draw"]): r["peak_spring_torque"] for r in rows if r["controller"] == "none"}
    out: dict[str, Any] = {}
    for name in reactions:
        mine = [r for r in rows if r["controller"] == name]
        entry: dict[str, Any] = {"cases": len(mine)}
        for m in ("peak_spring_torque", "link_excursion", "path_deviation", "clamp_torque"):
            vals = [r[m] for r in mine]
            entry[f"{m}_median"] = _stat(vals, np.median)
            entry[f"{m}_worst"] = _stat(vals, np.max)
        if none:
            ratio = [
                r["peak_spring_torque"] / none[int(r["draw"])]
                for r in mine
                if int(r["draw"]) in none and none[int(r["draw"])] > 0
            ]
            entry["peak_spring_torque_over_none_median"] = _stat(ratio, np.median)
            clamp = {int(r["draw"]): r["clamp_torque"] for r in rows if r["controller"] == "none"}
            ratio = [
                r["clamp_torque"] / clamp[int(r["draw"])]
                for r in mine
                if r["detected"] == 1.0 and clamp.get(int(r["draw"]), 0) > 0
            ]
            entry["clamp_torque_over_none_median"] = _stat(ratio, np.median)
        if partial:
            entry["cases_finished"] = len(mine)
        out[name] = entry
    return {"collision": collision, "reactions": out}


#: The collision scenario's physics, registered for the robustness kind.
PHYSICS = {system: CollisionPhysics(system) for system in ("joint", "robot")}
for _system, _physics in PHYSICS.items():
    kinds.register_physics(KIND, _system, _physics)


def describe() -> dict[str, Any]:
    """The study's fixed settings (for summary.json's head)."""
    return {
        "amplitudes": list(AMPLITUDES),
        "width": WIDTH,
        "move": MOVE,
        "move_time": MOVE_TIME,
        "impact_window": list(IMPACT_WINDOW),
        "free_motions": [list(m) for m in FREE_MOTIONS],
        "free_duration": FREE_DURATION,
        "gain": GAIN,
        "wall_stiffness": list(WALL_STIFFNESS),
        "wall_at": list(WALL_AT),
        "clamp_window": CLAMP_WINDOW,
    }


__all__ = [
    "AMPLITUDES",
    "FREE_MOTIONS",
    "METRICS",
    "PHYSICS",
    "Impact",
    "describe",
    "draw_impact",
    "draw_wall",
    "measure",
    "summarise",
]
