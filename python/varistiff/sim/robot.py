"""Robots with a VSA in every joint: a URDF's rigid links, one elastic joint per actuated
joint (the n-joint extension of (6)-(7), see ``docs/dynamics.md``), simulated in the core.

    arm = vs.robot("planar_2r", joints="vs_joint")
    r = vs.simulate(arm, "pd", preset=0.5, reference="step", amplitude=0.2, duration=2.0)
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from varistiff import _core, errors
from varistiff.errors import ParameterError, SimulationInterrupted, VaristiffError
from varistiff.files import robot_toml
from varistiff.model.config import DEFAULTS, defaults
from varistiff.model.joints import Joint
from varistiff.model.joints import joint as builtin_joint
from varistiff.model.observer import Observer, check_reaction
from varistiff.model.rigid_body import RigidBody, robot_urdf
from varistiff.model.scenario import Dissipation, SensorNoise
from varistiff.results.robot import RobotResult, csv_columns, observer_columns
from varistiff.sim import long_run, sampled_loop
from varistiff.sim.long_run import work_dict

JointLike = Joint | str | Path
#: The robot controllers' names (the core's ``spec::RobotControllerKind``).
ROBOT_CONTROLLERS: tuple[str, ...] = tuple(DEFAULTS["robot_controller_kinds"])
#: Per robot controller name: ``feedback`` (False for zero torque), ``scheduled`` (gains
#: designed every step: takes ``design``
#: and ``k_tot``, has a designed loop) and ``structure`` (``"decentralised"``,
#: ``"modal"``, None: not the state feedback (12)), from the core.
ROBOT_CONTROLLER_PROPERTIES: dict[str, dict[str, Any]] = dict(
    DEFAULTS["robot_controller_properties"]
)
#: The robot controllers whose gains are designed every step (gain scheduling (14)).
SCHEDULED_ROBOT_CONTROLLERS: tuple[str, ...] = tuple(
    k for k in ROBOT_CONTROLLERS if ROBOT_CONTROLLER_PROPERTIES[k]["scheduled"]
)
ROBOT_REFERENCES = ("step", "hold")
_CONFIG = defaults("config")
#: A robot run's defaults (controller, preset, move, impact time), from the core's
#: ``spec::RobotRunSpec``.
_RUN = defaults("robot")


def _one_joint(j: JointLike) -> Joint:
    if isinstance(j, Joint):
        return j
    path = Path(j)
    if path.suffix == ".toml":
        from_file = getattr(Joint, "from_file", None)
        if from_file is None:
            raise ParameterError(f"joint = {str(j)!r}: joint files are not supported", "joints")
        return from_file(path)
    return builtin_joint(str(j))


class Robot:
    """A robot: the rigid links of a URDF, and one VSA joint per actuated (revolute) joint.

    urdf: path of the URDF file (only ``<inertial>`` and the joints' kinematics matter;
    gravity along -z, 9.81 m/s^2). joints: one joint for all joints, or one per joint in
    the URDF's joint order, each a :class:`Joint`, a built-in joint name or a joint file.
    The link inertia J_q and gravity of each joint come from the URDF; a joint's own
    ``j_q`` is not used. Immutable.
    """

    def __init__(self, urdf: str | Path, joints: JointLike | Sequence[JointLike] = "vs_joint"):
        self._rigid = RigidBody.from_urdf(str(urdf))
        self.urdf = Path(urdf)
        n = self._rigid.n
        if isinstance(joints, (Joint, str, Path)):
            chosen = [_one_joint(joints)] * n
        else:
            chosen = [_one_joint(j) for j in joints]
            if len(chosen) != n:
                raise ParameterError(
                    f"joints has {len(chosen)} entries: the robot {self.name!r} has {n} "
                    "joints (give one joint for all, or one per joint)",
                    "joints",
                    value=float(len(chosen)),
                )
        self.joints: tuple[Joint, ...] = tuple(chosen)

    @classmethod
    def from_urdf(cls, path: str | Path, joints: JointLike | Sequence[JointLike] = "vs_joint"):
        """A robot from any URDF file; ``joints`` as in :class:`Robot`."""
        return cls(path, joints)

    @classmethod
    def from_file(cls, path: str | Path) -> Robot:
        """A robot from a TOML robot file (see :mod:`varistiff.files.robot_file`)."""
        return robot_toml.load(cls, path)

    def to_toml(self) -> str:
        """The robot as robot-file text; ``Robot.from_file`` reads it back exactly."""
        return robot_toml.dumps(self)

    def save(self, path: str | Path) -> None:
        """Writes the robot as a TOML robot file at ``path``."""
        robot_toml.save(self, path)

    @property
    def name(self) -> str:
        """The URDF's robot name."""
        return str(self._rigid.name)

    @property
    def n(self) -> int:
        """Number of joints (degrees of freedom)."""
        return int(self._rigid.n)

    @property
    def joint_names(self) -> list[str]:
        """The URDF's actuated joints, in q order."""
        return list(self._rigid.joint_names)

    @property
    def rigid_body(self) -> RigidBody:
        """The rigid-body model: M(q), h, g(q), dg/dq, ABA (:mod:`varistiff.model.rigid_body`)."""
        return self._rigid

    def sigma_from_fraction(self, preset: float | Sequence[float]) -> list[float]:
        """Adjuster positions for a stiffness preset per joint (fraction of each element's
        sigma range, 1 = stiffest), one value for all joints or one per joint."""
        fractions = [preset] * self.n if np.isscalar(preset) else list(preset)  # type: ignore[list-item]
        if len(fractions) != self.n:
            raise ParameterError(
                f"preset has {len(fractions)} values: the robot has {self.n} joints", "preset"
            )
        pairs = zip(self.joints, fractions, strict=True)
        return [j.element.sigma_from_fraction(float(f)) for j, f in pairs]

    def __repr__(self) -> str:
        kinds = ", ".join(sorted({j.name for j in self.joints}))
        return f"Robot({self.name!r}, n={self.n}, joints={kinds})"


def robot(
    name_or_path: str | Path, joints: JointLike | Sequence[JointLike] | None = None
) -> Robot:
    """A built-in robot (``varistiff.builtin_robots()``), any URDF path, or a robot file
    (``.toml``, see :mod:`varistiff.files.robot_file`), with ``joints`` (see :class:`Robot`;
    default: the robot file's joints, else ``"vs_joint"``; given with a robot file, they
    replace the file's)."""
    if robot_toml.looks_like_robot_file(name_or_path):
        arm = robot_toml.load(Robot, name_or_path)
        return arm if joints is None else Robot(arm.urdf, joints)
    return Robot(robot_urdf(name_or_path), "vs_joint" if joints is None else joints)


def one_link_robot(
    joint: JointLike, path: str | Path, mass: float = 1.0, com: float = 0.0
) -> Robot:
    """The single joint as the one-link robot: a link of the joint's own link inertia J_q
    about the axis, of ``mass`` (kg, > 0) with its centre ``com`` (m, >= 0, with
    ``mass * com**2 < J_q``) below the axis (gravity m g com sin q; 0: none), written as a
    URDF to ``path`` (a file; it must stay while the robot is used)."""
    j = builtin_joint(joint) if not isinstance(joint, Joint) else joint
    if not (math.isfinite(mass) and mass > 0.0):
        raise ParameterError(f"mass = {mass!r} kg must be > 0", "mass", value=mass)
    i_c = j.J_q - mass * com * com
    if not (math.isfinite(com) and com >= 0.0 and i_c > 0.0):
        raise ParameterError(
            f"com = {com!r} m must be >= 0 with mass * com^2 < J_q = {j.J_q} kg m^2",
            "com", value=com,
        )  # fmt: skip
    path = Path(path)
    path.write_text(f"""<robot name="one_link"><link name="base"/>
  <link name="arm"><inertial><origin xyz="0 0 {-com!r}"/><mass value="{mass!r}"/>
    <inertia ixx="{i_c!r}" ixy="0" ixz="0" iyy="{i_c!r}" iyz="0" izz="{i_c!r}"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 1 0"/></joint></robot>
""")
    return Robot.from_urdf(path, joints=j)


def _vector(name: str, v: float | Sequence[float] | None, n: int) -> list[float] | None:
    if v is None:
        return None
    values = [float(v)] * n if np.isscalar(v) else [float(x) for x in v]  # type: ignore[union-attr]
    if len(values) != n:
        raise ParameterError(f"{name} has {len(values)} values: the robot has {n} joints", name)
    for x in values:
        if not math.isfinite(x):
            raise ParameterError(f"{name} = {x} must be finite", name, value=x)
    return values


def simulate_robot(
    robot: Robot,
    controller: str = _RUN["controller"],
    *,
    preset: float | Sequence[float] = _RUN["preset"],
    reference: str = _RUN["reference"],
    amplitude: float = _RUN["amplitude"],
    q0: float | Sequence[float] | None = None,
    q1: float | Sequence[float] | None = None,
    t0: float = _RUN["t0"],
    move_duration: float = _RUN["move_duration"],
    duration: float | None = None,
    model: str | None = None,
    control_rate: float | None = None,
    physics_rate: float | None = None,
    integrator: str | None = None,
    kp: float | Sequence[float] | None = None,
    kd: float | Sequence[float] | None = None,
    spring_damping: float = _RUN["spring_damping"],
    impact: tuple[int, float, float] | None = None,
    impact_time: float = _RUN["impact_time"],
    feed_forward: str | None = None,
    raise_on_error: bool = False,
    noise: SensorNoise | None = None,
    log_every: int = 1,
    log_rate: float | None = None,
    memory_limit: float | str | None = None,
    progress: bool | None = None,
    control: Any = None,
    k_tot: float | Sequence[float] | None = None,
    mech_ratio: float | None = None,
    gravity_compensation: str | None = None,
    stream: Any = None,
    design: str = _RUN["design"],
    dissipation: Dissipation | None = None,
    controller_robot: Robot | None = None,
    delay_steps: int = 0,
    sampling_aware: bool = _RUN["sampling_aware"],
    observer: Observer | None = None,
    reaction: str = "none",
    rtol: float | None = None,
    atol: float | None = None,
    disturbance: Mapping[int, Any] | None = None,
) -> RobotResult:
    """Simulates ``robot`` (see :func:`varistiff.simulate`, which dispatches here).

    controller: ``"state-feedback"`` (the paper's (12) on every joint, scheduled on k_phi,i,
    M_ii(q), dg_i/dq_i), ``"modal"`` ((12) designed mode by mode and coupled back, see
    docs/control.md), ``"fixed-gain"`` (the decentralised gains designed once at q0), ``"pd"``
    (decentralised motor PD with gravity through the springs) or ``"none"`` (zero motor torque).
    preset: stiffness preset per joint (fraction, 1 = stiffest). reference: ``"step"`` moves
    every joint by ``amplitude`` (rad) from q0, or to ``q1`` when given (a joint-space
    point-to-point move, C4-smooth, from ``t0`` s lasting ``move_duration`` s); ``"hold"`` holds
    q0. q0: start configuration (rad, default 0), at rest with relaxed springs. duration (s),
    control_rate, physics_rate (Hz), model (``"full"`` or ``"reduced"``) and integrator
    (``"rk4"``, ``"semi-implicit"`` or ``"euler"``, ``"adaptive"``: error-controlled
    Dormand-Prince 5(4) with ``rtol`` (-, in [1e-13, 0.1]) and ``atol`` (rad, rad/s, J; in
    [1e-15, 1])): core defaults when None.
    kp (N m/rad), kd (N m s/rad): PD gains, one or per joint. spring_damping: viscous spring
    damping d_phi (N m s/rad, >= 0). impact: (joint counted from 1, peak torque N m, width s), a
    smooth torque pulse at ``impact_time`` s. feed_forward (state feedback): ``"full"`` (the
    default: inverse dynamics tau_d = RNEA(q_d, dq_d, ddq_d) through the springs, (11) and (13)
    generalised) or ``"none"`` (gravity g(q_d) only, theta_d by (18)).

    k_tot (state feedback, modal): total-stiffness mode, (15)-(17) on every joint: joint i
    realises the total stiffness ``k_tot`` (N m/rad, > 0; one or per joint) with the mechanical
    stiffness ``mech_ratio * k_tot`` (> 1, default the single joint's 3), sigma_d,i solved from
    its tau_d every step; ``preset`` is then only the start. The modal design ties each mode to
    the stiffness [T' K_tot T]_ii along its shape: its static stiffness matrix is K_tot up to
    T' K_tot T's off-diagonal (docs/control.md, Sec. 8). gravity_compensation: ``"desired"``
    (g(q_d)) or ``"online"`` (g(q) measured); default online with ``k_tot``, desired otherwise.

    design (``"state-feedback"``, ``"modal"``): ``"robust"`` or ``"paper"``, as the single
    joint's (docs/control.md, Secs. 9-10): the robust design's bandwidth floor of joint i is
    sqrt(k_stiff,i / M_ii(q)), k_stiff,i its spring's stiffest k_phi; of mode i
    sqrt([T' K_stiff T]_ii). The robots' default is the paper's (the core's
    ``spec::ROBOT_DESIGN``; measured in docs/robustness.md, "The multi-joint arms").
    ``"fixed-gain"`` holds the paper's gains.
    sampling_aware (``"state-feedback"``, ``"modal"``, ``"fixed-gain"``): design the gains for
    the loop sampled at ``control_rate`` with the torque held, placing the sampled eigenvalues
    at exp(s T) of the design's targets s (docs/control.md, Sec. 8, "The sampled loop"); default
    False, the paper's continuous design. Needed where the designed poles are fast against the
    rate (arm7's light wrists at stiff presets and 1 kHz: the continuous design's sampled loop
    is unstable there).

    Model errors (robustness studies): dissipation (a :class:`varistiff.Dissipation`, every
    joint; replaces ``spring_damping``), controller_robot (the controller's model of the robot,
    the same joints count: e.g. other link masses or stiffness maps; default the plant),
    delay_steps (motor torques applied 0..16 control steps late).

    observer: a :class:`varistiff.Observer` (gain K_O, threshold or ``"auto"``) runs the
    momentum observer on the controller's model of the robot; the result then has the columns
    ``r_i`` (residual, N m), ``tau_ext_i`` (applied external torque, N m) and, with
    ``Observer(band=...)``, ``r_bp_i`` (the band-passed residual the threshold sees, N m), and
    ``params["collision"]`` (detection, its delay after the contact's start, the thresholds, the
    peak |r_i| / threshold_i: the keys in docs/safety.md, "Using it"). reaction: ``"none"``,
    ``"stiffness"`` (softest presets), ``"float"`` (gravity compensation only) or ``"retract"``
    (references 0.1 rad along the residual), from the step after a detection; only with
    ``observer``.

    disturbance: ``{joint counted from 1: disturbance}``, an external torque on those links: a
    :class:`varistiff.Wall` (a stiff obstacle, the clamping contact), a
    :class:`varistiff.Pulse`, :class:`varistiff.ConstantTorque` or
    :class:`varistiff.SineTorque`; a joint may not have both this and ``impact``.

    noise: a :class:`varistiff.SensorNoise` applied to every joint's measurement (one seeded
    stream, joint by joint; the one-link robot measures as the single joint). Long runs:
    ``log_every``, ``log_rate``, ``memory_limit``, ``progress``, ``control`` and ``stream`` as
    for one joint (:func:`varistiff.sim.joint.simulate`, docs/reliability.md); the log holds
    10 n + 5 signals (8 bytes a sample), a streamed ``.csv`` the columns of
    :meth:`RobotResult.to_csv`, ``.parquet``/``.pq`` every signal, a callable's segments every
    signal and the observer's columns when there is one.
    """
    a = dict(locals())  # the arguments by name, for the helpers below
    run = _RobotRun.checked(a)
    result, params, err, err_class = _run(a, run)
    result.params["min_sampled_damping"] = xi = _min_sampled_damping(robot, params)
    sampled_loop.warn_if_poor(xi, f"simulate({robot.name}, {controller!r})", run.rate)
    if err is not None and raise_on_error:
        raise getattr(errors, err_class or "SimulationError", errors.SimulationError)(err)
    return result


def _run(a: dict[str, Any], run: _RobotRun) -> tuple[RobotResult, dict[str, Any], Any, Any]:
    """The core's run of :func:`simulate_robot`'s arguments ``a``: the result, its params,
    the error (None or its message) and the error's class name. An interrupted run raises
    :class:`SimulationInterrupted` carrying the partial result."""
    duration, observer = a["duration"], a["observer"]
    streamed: dict[str, Any] = {}
    signals, names, err, err_class, counts, collision = long_run.run_robot(
        _core_call(a, run),
        duration=_CONFIG["duration"] if duration is None else duration,
        control_rate=run.rate,
        log_every=run.every,
        signals=1 + 10 * run.n + 4,
        memory_limit=a["memory_limit"],
        progress=a["progress"],
        control=a["control"],
        label=f"simulating {a['robot'].name}",
        stream=a["stream"],
        n_joints=run.n,
        params=streamed,
        extra_columns=observer_columns(run.n, observer),
    )
    params = _run_params(a, run, counts, streamed, collision)
    if err_class == long_run.INTERRUPTED:
        partial = RobotResult(
            signals, dict(params, interrupted=True), err, names=names, n=run.n,
            csv=csv_columns(run.n), _from_core=True,
        )  # fmt: skip
        raise SimulationInterrupted(err, partial)
    result = RobotResult(signals, params, err, names=names, n=run.n, csv=csv_columns(run.n),
                         _from_core=True)  # fmt: skip
    return result, params, err, err_class


@dataclasses.dataclass(frozen=True)
class _RobotRun:
    """What :func:`simulate_robot` derives from its arguments before the run: the joint
    count, start and target configurations, adjuster positions, the core's impact tuple,
    the control rate (Hz) and the log decimation."""

    n: int
    start: list[float]
    target: list[float] | None
    sigma: list[float]
    impact: tuple[int, float, float, float] | None
    rate: float
    every: int

    @classmethod
    def checked(cls, a: dict[str, Any]) -> _RobotRun:
        """The derived values of :func:`simulate_robot`'s arguments ``a`` (by name), each
        argument checked first (a :class:`ParameterError` naming it)."""
        robot, controller, reference = a["robot"], a["controller"], a["reference"]
        n = robot.n
        if controller not in ROBOT_CONTROLLERS:
            raise ParameterError(
                f"controller = {controller!r} is not available for robots: valid are "
                + ", ".join(ROBOT_CONTROLLERS),
                "controller",
            )
        if reference not in ROBOT_REFERENCES:
            raise ParameterError(
                f"reference = {reference!r} is unknown for robots: valid are "
                + ", ".join(ROBOT_REFERENCES),
                "reference",
            )
        start = _vector("q0", 0.0 if a["q0"] is None else a["q0"], n)
        assert start is not None
        target = _vector("q1", a["q1"], n)
        if reference == "step" and target is None:
            target = [q + float(a["amplitude"]) for q in start]
        if reference == "hold":
            target = None
        sigma = robot.sigma_from_fraction(a["preset"])
        core_impact = None
        if a["impact"] is not None:
            link, torque, width = a["impact"]
            if not 1 <= int(link) <= n:
                raise ParameterError(
                    f"impact joint {link} does not exist: valid are 1..{n}", "impact"
                )
            core_impact = (int(link) - 1, float(torque), float(a["impact_time"]), float(width))
        control_rate = a["control_rate"]
        rate = 1.0 / _CONFIG["control_dt"] if control_rate is None else control_rate
        every = long_run.log_every_for(a["log_rate"], rate, a["log_every"])
        _check_model_errors(a)
        return cls(n, start, target, sigma, core_impact, rate, every)


def _check_model_errors(a: dict[str, Any]) -> None:
    """Checks :func:`simulate_robot`'s noise, model-error and observer arguments."""
    noise, dissipation = a["noise"], a["dissipation"]
    controller_robot, delay_steps = a["controller_robot"], a["delay_steps"]
    observer, reaction = a["observer"], a["reaction"]
    n = a["robot"].n
    if observer is not None and isinstance(observer, Observer):
        observer.core_threshold(n)
    for joint, d in (a["disturbance"] or {}).items():
        if not (isinstance(joint, int) and 1 <= joint <= n):
            raise ParameterError(
                f"disturbance joint {joint!r} does not exist: valid are 1..{n}", "disturbance"
            )
        if not hasattr(d, "to_dict") or getattr(d, "core_section", None) != "disturbance":
            raise ParameterError(
                f"disturbance on joint {joint} = {d!r} must be a varistiff.Wall, Pulse, "
                "ConstantTorque or SineTorque", "disturbance",
            )
        if a["impact"] is not None and int(a["impact"][0]) == joint:
            raise ParameterError(
                f"joint {joint} has both an impact and a disturbance: give one", "disturbance"
            )
    if noise is not None and not isinstance(noise, SensorNoise):
        raise ParameterError(f"noise = {noise!r} must be a varistiff.SensorNoise", "noise")
    if dissipation is not None and not isinstance(dissipation, Dissipation):
        raise ParameterError(
            f"dissipation = {dissipation!r} must be a varistiff.Dissipation", "dissipation"
        )
    if controller_robot is not None and not isinstance(controller_robot, Robot):
        raise ParameterError(
            f"controller_robot = {controller_robot!r} must be a varistiff.Robot",
            "controller_robot",
        )
    ok_delay = isinstance(delay_steps, int) and not isinstance(delay_steps, bool)
    if not ok_delay or not 0 <= delay_steps <= 16:
        raise ParameterError(
            f"delay_steps = {delay_steps!r} must be an integer in [0, 16]", "delay_steps",
            None, 0.0, 16.0,
        )
    if observer is not None and not isinstance(observer, Observer):
        raise ParameterError(f"observer = {observer!r} must be a varistiff.Observer", "observer")
    check_reaction(reaction)
    if observer is None and reaction != "none":
        raise ParameterError(f"reaction = {reaction!r} needs an observer", "reaction")


def controller_spec(kind: str, kw: Mapping[str, Any], n: int) -> dict[str, Any]:
    """The core's ``RobotControllerSpec`` (a dict) of the robot controller ``kind`` with the
    keywords ``kw`` of :func:`simulate_robot` (``kp``, ``kd``, ``feed_forward``,
    ``gravity_compensation``, ``k_tot``, ``mech_ratio``, ``design``, ``sampling_aware``,
    ``delay_steps``) for ``n`` joints; a keyword that is None or missing takes the core's
    default."""
    spec: dict[str, Any] = {"kind": kind}
    for name in ("kp", "kd", "k_tot"):
        spec[name] = _vector(name, kw.get(name), n)
    for name in ("feed_forward", "gravity_compensation", "design", "delay_steps"):
        spec[name] = kw.get(name)
    mech, aware = kw.get("mech_ratio"), kw.get("sampling_aware")
    spec["mech_ratio"] = None if mech is None else float(mech)
    spec["sampling_aware"] = None if aware is None else bool(aware)
    return {k: v for k, v in spec.items() if v is not None}


def _core_call(a: dict[str, Any], run: _RobotRun):
    """The core's robot run for :func:`simulate_robot`'s arguments ``a``, as the
    ``(control, sink)`` callable :func:`varistiff.sim.long_run.run_robot` takes."""
    robot, n = a["robot"], run.n
    noise, dissipation, observer = a["noise"], a["dissipation"], a["observer"]
    controller_robot = a["controller_robot"]
    call = functools.partial(
        _core.simulate_robot,
        str(robot.urdf),
        [j._core for j in robot.joints],
        run.sigma,
        run.start,
        controller_spec(a["controller"], a, n),
        q1=run.target,
        t0=float(a["t0"]),
        move_duration=float(a["move_duration"]),
        model=a["model"],
        duration=a["duration"],
        control_rate=a["control_rate"],
        physics_rate=a["physics_rate"],
        integrator=a["integrator"],
        spring_damping=float(a["spring_damping"]),
        impact=run.impact,
        noise=None if noise is None else noise.to_dict(),
        log_every=run.every,
        dissipation=None if dissipation is None else dissipation.to_dict(),
        controller_urdf=None if controller_robot is None else str(controller_robot.urdf),
        controller_joints=None
        if controller_robot is None
        else [j._core for j in controller_robot.joints],
        observer_gain=None if observer is None else float(observer.gain),
        observer_threshold=None if observer is None else observer.core_threshold(n),
        observer_band=None if observer is None else observer.band,
        observer_torque="deflection" if observer is None else observer.torque,
        reaction=a["reaction"],
        rtol=a["rtol"],
        atol=a["atol"],
        disturbances=None
        if not a["disturbance"]
        else [(int(j) - 1, d.to_dict()) for j, d in sorted(a["disturbance"].items())],
    )
    return lambda control, sink: call(control=control, stream=sink)


def _run_params(
    a: dict[str, Any], run: _RobotRun, counts: Any, streamed: dict[str, Any], collision: Any
) -> dict[str, Any]:
    """A robot run's ``params``: :func:`simulate_robot`'s arguments ``a``, what it derived
    (``run``), the core's counters, the stream's entries and the observer's collision."""
    robot, preset, k_tot = a["robot"], a["preset"], a["k_tot"]
    noise, dissipation, observer = a["noise"], a["dissipation"], a["observer"]
    controller_robot = a["controller_robot"]
    return {
        "robot": robot.name,
        "urdf": str(robot.urdf),
        "n": run.n,
        "joint_names": robot.joint_names,
        "joints": [j.name for j in robot.joints],
        "controller": a["controller"],
        "preset": preset if np.isscalar(preset) else list(preset),  # type: ignore[arg-type]
        "sigma": run.sigma,
        "reference": a["reference"],
        "q0": run.start,
        "q1": run.target,
        "t0": a["t0"],
        "move_duration": a["move_duration"],
        "duration": a["duration"],
        "model": a["model"],
        "control_rate": a["control_rate"],
        "physics_rate": a["physics_rate"],
        "integrator": a["integrator"],
        "rtol": a["rtol"],
        "atol": a["atol"],
        "kp": a["kp"],
        "kd": a["kd"],
        "spring_damping": a["spring_damping"],
        "impact": list(a["impact"]) if a["impact"] else None,
        "impact_time": a["impact_time"],
        "feed_forward": a["feed_forward"],
        "end_stop_hits": counts[0],
        "work": work_dict(counts),
        "noise": None if noise is None else noise.to_dict(),
        "log_every": run.every,
        "k_tot": k_tot if k_tot is None or np.isscalar(k_tot) else list(k_tot),  # type: ignore[arg-type]
        "mech_ratio": a["mech_ratio"],
        "gravity_compensation": a["gravity_compensation"],
        **streamed,
        "design": a["design"],
        "dissipation": None if dissipation is None else dissipation.to_dict(),
        "controller_robot": None if controller_robot is None else str(controller_robot.urdf),
        "delay_steps": a["delay_steps"],
        "sampling_aware": bool(a["sampling_aware"]),
        "observer": None if observer is None else dataclasses.asdict(observer),
        "reaction": a["reaction"],
        "disturbance": None
        if not a["disturbance"]
        else {int(j): d.to_dict() for j, d in sorted(a["disturbance"].items())},
        "collision": collision,
    }


def _min_sampled_damping(robot: Robot, params: dict[str, Any]) -> float | None:
    """min_sampled_damping of a robot run (:mod:`varistiff.sim.sampled_loop`): the run's
    scheduled controller designed at rest at its start and target configurations, the
    coupled loop sampled at the control rate. None for controllers without a designed loop
    (pd, fixed-gain, none), or where no configuration has one (a preset that cannot hold
    the arm there)."""
    if params["controller"] not in SCHEDULED_ROBOT_CONTROLLERS:
        return None
    configs = [params["q0"]] + ([params["q1"]] if params["q1"] is not None else [])
    worst = math.inf
    for q in configs:
        try:
            d = robot_gains(robot, q, params["preset"], params["controller"],
                            design=params["design"], control_rate=params["control_rate"],
                            sampling_aware=params["sampling_aware"])
        except VaristiffError:
            continue
        worst = min(worst, *d["sampled_damping"])
    return None if worst == math.inf else float(worst)


def robot_gains(
    robot: Robot,
    q: float | Sequence[float] | None = None,
    preset: float | Sequence[float] = 1.0,
    controller: str = _RUN["controller"],
    design: str = _RUN["design"],
    control_rate: float | None = None,
    sampling_aware: bool = _RUN["sampling_aware"],
) -> dict[str, Any]:
    """The gains ``controller`` (``"state-feedback"`` or ``"modal"``, default the robots'
    default, of ``design`` ``"robust"`` or ``"paper"``) designs at rest at
    configuration ``q`` (rad, default 0), as n x n matrices in the convention
    ``tau_m = tau_ff + Kp e_theta + Kd de_theta + Kt e_tau + Ks de_tau`` (the matrix form of
    (12)), with the linearised robot (``M``, ``B``, ``K`` = diag(k_phi), ``dg_dq``) and
    ``damping``: the damping ratios of the coupled closed loop's eigenvalues, sorted, and
    ``bounds_active``: per joint (decentralised) or per mode in ascending modal frequency
    (modal), whether a gain bound changed the design there (docs/control.md, Sec. 8).
    ``sampled_damping``: the damping ratios of the same loop sampled at ``control_rate``
    (Hz, > 0; default the core's) with the torque held, each eigenvalue z as the pole
    ln(z) / T (negative: unstable). sampling_aware: the gains designed for that sampled
    loop (see :func:`simulate_robot`; default the robots' default, on)."""
    n = robot.n
    config = _vector("q", 0.0 if q is None else q, n)
    rate = 1.0 / _CONFIG["control_dt"] if control_rate is None else float(control_rate)
    mats, damping, sampled, active = _core.robot_gains(
        str(robot.urdf),
        [j._core for j in robot.joints],
        robot.sigma_from_fraction(preset),
        config,
        controller_spec(controller, {"design": design, "sampling_aware": sampling_aware}, n),
        control_rate=rate,
    )
    keys = ("Kp", "Kd", "Kt", "Ks", "M", "B", "K", "dg_dq")
    out: dict[str, Any] = {k: m for k, m in zip(keys, mats, strict=True)}
    out["damping"] = list(damping)
    out["sampled_damping"] = list(sampled)
    out["control_rate"] = rate
    out["sampling_aware"] = bool(sampling_aware)
    out["bounds_active"] = list(active)
    out["q"] = config
    out["controller"] = controller
    out["design"] = design
    return out
