"""``Plant`` and ``Controller``: a joint or a robot stepped from Python, one control
period (or any whole number of physics steps) at a time, with the core's plant,
integrator, sensors and controllers, the very objects ``varistiff.simulate`` runs.

    plant = vs.Plant("vs_joint", preset=0.5)
    ctrl = vs.Controller("vs_joint", "state-feedback", preset=0.5)
    for _ in range(3000):
        plant.step(ctrl.step(plant.measure()))
"""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np

from varistiff import _core
from varistiff.errors import ParameterError
from varistiff.model.joints import Joint
from varistiff.model.observer import Observer, check_reaction
from varistiff.sim.joint import _CONFIG, _KIND, _dt
from varistiff.sim.robot import _RUN, Robot, _vector, controller_spec
from varistiff.sim.robot import ROBOT_CONTROLLERS as _ROBOT_CONTROLLERS
from varistiff.stepping.setup import as_system, joint_setup, robot_plant_args
from varistiff.stepping.types import Command, Detection, JointState, Measurement, RobotState

_INFO = ("theta_d", "tau_d", "kp", "kd", "kt", "ks", "bounds_active")


def _finite_float(name: str, v: Any) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {v!r} must be a number", name) from None
    if x != x or x in (float("inf"), float("-inf")):
        raise ParameterError(f"{name} = {x} must be finite", name, value=x)
    return x


class Plant:
    """A joint or robot plant with its state, stepped from Python.

    system: a :class:`varistiff.Joint` (or a built-in joint name) or a
    :class:`varistiff.Robot`. The keywords are ``varistiff.simulate``'s that shape the
    plant: for a joint ``preset`` (fraction of the sigma range, 1 = stiffest), ``sigma``,
    ``initial``, ``model`` (``"full"``/``"reduced"``), ``gravity``, ``dissipation``,
    ``adjuster``, ``disturbance``, ``physics_rate`` and ``control_rate`` (Hz),
    ``integrator``, ``noise`` (a :class:`varistiff.SensorNoise`), ``testbed`` (``True`` or a
    :class:`varistiff.TestBed`: the bench's plant); for a robot ``preset``, ``q0`` (rad),
    ``model``, ``physics_rate``, ``control_rate``, ``integrator``, ``spring_damping``,
    ``dissipation``, ``noise``, and the external torques ``impact`` ((joint from 1, peak
    N m, width s), a smooth pulse at ``impact_time`` s) and ``disturbance`` (``{joint from
    1: a varistiff.Wall, Pulse, ConstantTorque or SineTorque}``), applied as
    ``simulate``'s. ``control_rate`` only sets the default ``duration`` of
    :meth:`step` (one control period). log: keep the last ``log`` steps (an int >= 1;
    None: no log) in :attr:`log`.
    """

    def __init__(self, system: Any, *, log: int | None = None, **kw: Any):
        self.system = as_system(system)
        self.is_robot = isinstance(self.system, Robot)
        if self.is_robot:
            robot: Robot = self.system  # type: ignore[assignment]
            kw.setdefault("preset", _RUN["preset"])
            self.control_dt = _dt("control_rate", kw.get("control_rate"), _CONFIG["control_dt"])
            args = robot_plant_args(robot, kw)
            self._core = _core.RobotPlant(
                args.pop("urdf"), args.pop("joints"), args.pop("sigma"), args.pop("q0"), **args
            )
            self.n = robot.n
        else:
            joint: Joint = self.system  # type: ignore[assignment]
            plant_joint, _cj, _ctrl, spec, self.control_dt = joint_setup(joint, "none", kw)
            self._core = _core.JointPlant(plant_joint._core, spec)
            self.n = 1
        self.physics_dt = float(self._core.physics_dt)
        if log is not None and (not isinstance(log, int) or isinstance(log, bool) or log < 1):
            raise ParameterError(f"log = {log!r} must be an integer >= 1 or None", "log")
        self._log: deque | None = None if log is None else deque(maxlen=log)

    # state ------------------------------------------------------------------------------
    def reset(self, state: Any = None, seed: int | None = None) -> None:
        """Back to t = 0 at ``state`` (a :class:`JointState` / :class:`RobotState`, or the
        values ``[theta, q, sigma, dtheta, dq, dsigma]``, 6 n for a robot in blocks; None:
        the initial state), the sensor noise re-seeded with ``seed`` (None: the configured
        seed). Clears the log."""
        values = None
        if state is not None:
            arr = state.to_array() if hasattr(state, "to_array") else np.asarray(state, float)
            if arr.shape != (6 * self.n,):
                raise ParameterError(
                    f"state has shape {arr.shape}: expected ({6 * self.n},)", "state"
                )
            values = [float(x) for x in arr]
        if seed is not None and (not isinstance(seed, (int, np.integer)) or seed < 0):
            raise ParameterError(f"seed = {seed!r} must be an integer >= 0", "seed")
        self._core.reset(values, None if seed is None else int(seed))
        if self._log is not None:
            self._log.clear()

    @property
    def t(self) -> float:
        """Time since the reset (s)."""
        return float(self._core.t)

    @property
    def state(self) -> JointState | RobotState:
        """The true state (a :class:`JointState`, or a :class:`RobotState` for a robot)."""
        if self.is_robot:
            y = self._core.state()
            n = self.n
            b = [y[i * n:(i + 1) * n].copy() for i in range(6)]
            return RobotState(self.t, *b, float(y[6 * n]), float(y[6 * n + 1]))
        theta, q, sigma, dtheta, dq, dsigma = self._core.state()
        return JointState(self.t, theta, q, sigma, dtheta, dq, dsigma)

    def energies(self) -> dict[str, float]:
        """Dissipated energy ``E_diss`` and input work ``W_in`` since the reset (J)."""
        if self.is_robot:
            y = self._core.state()
            return {"E_diss": float(y[6 * self.n]), "W_in": float(y[6 * self.n + 1])}
        e, w, _hits = self._core.energies()
        return {"E_diss": e, "W_in": w}

    def measure(self) -> Measurement:
        """What the sensors measure now (noise drawn where set), as the simulator's
        controller sees it."""
        if self.is_robot:
            t, m = self._core.measure()
            n = self.n
            return Measurement(t, m[:n], m[3 * n:4 * n], m[n:2 * n], m[4 * n:5 * n],
                               m[2 * n:3 * n])
        raw = self._core.measure()
        meas = Measurement(*raw)
        object.__setattr__(meas, "_raw", raw)
        return meas

    def joint_torque(self) -> np.ndarray:
        """What an ideal joint-torque sensor between each spring and its link reads now
        (N m, one per joint; a robot only): the plant's own spring torque, for a
        :class:`Controller` whose observer has ``torque="sensor"``."""
        if not self.is_robot:
            raise ParameterError(
                "joint_torque: a joint's plant has no torque-sensor reading; step the joint "
                "as the one-link robot (vs.one_link_robot)", "joint_torque")
        return np.asarray(self._core.joint_torque())

    # stepping ---------------------------------------------------------------------------
    def step(self, command: Any, duration: float | None = None) -> None:
        """Holds ``command`` (a :class:`Command` or ``(tau_theta, sigma_d)``: motor torque
        N m, saturated at the joint's limit, and adjuster set-point, applied now; arrays of
        n for a robot) over ``duration`` (s, a whole number of physics steps; None: one
        control period). A divergence raises :class:`varistiff.SimulationError`, the state
        staying at the last good step."""
        if isinstance(command, Command):
            tau, sd = command.tau_theta, command.sigma_d
        else:
            try:
                tau, sd = command
            except (TypeError, ValueError):
                raise ParameterError(
                    f"command = {command!r} must be a Command or (tau_theta, sigma_d)",
                    "command") from None
        d = self.control_dt if duration is None else duration
        if self.is_robot:
            tau = np.ascontiguousarray(tau, dtype=float)
            sd = np.ascontiguousarray(sd, dtype=float)
            for name, a in (("tau_theta", tau), ("sigma_d", sd)):
                if a.shape != (self.n,):
                    raise ParameterError(
                        f"{name} has shape {a.shape}: the robot has {self.n} joints", name)
            self._core.step(tau, sd, float(d))
        else:
            tau, sd = float(tau), float(sd)
            self._core.step(tau, sd, float(d))
        if self._log is not None:
            self._log.append((self.t, self._core.state(), tau, sd))

    @property
    def log(self) -> dict[str, np.ndarray] | None:
        """The last steps (at most ``log``): ``t`` after each step, the state then
        (``state``, rows of ``[theta, q, sigma, dtheta, dq, dsigma]``, blocks of n for a
        robot, then for a robot the energies) and the command held before it
        (``tau_theta``, ``sigma_d``). None without a log."""
        if self._log is None:
            return None
        rows = list(self._log)
        n = self.n
        return {
            "t": np.array([r[0] for r in rows]),
            "state": np.array([np.asarray(r[1], float) for r in rows]).reshape(
                len(rows), len(rows[0][1]) if rows else 6 * n),
            "tau_theta": np.array([r[2] for r in rows], float).reshape(len(rows), n),
            "sigma_d": np.array([r[3] for r in rows], float).reshape(len(rows), n),
        }

    def __repr__(self) -> str:
        return f"Plant({self.system!r}, t={self.t})"


class Controller:
    """A built-in controller stepped beside a :class:`Plant`: the one
    ``varistiff.simulate(system, kind, **kw)`` runs, with its reference.

    system: a joint (or name) or a robot. kind: a joint's controller name or
    :class:`varistiff.ControllerSpec`, or a robot's controller name (one of
    :data:`varistiff.sim.robot.ROBOT_CONTROLLERS`, the core's kinds). The keywords are
    ``simulate``'s: for a joint
    ``preset``, ``sigma``, ``reference``, ``model``, ``gravity``, ``control_rate``,
    ``controller_joint``, ``testbed``, ...; for a robot ``preset``, ``reference``
    (``"step"``/``"hold"``), ``amplitude``, ``q0``, ``q1``, ``t0``, ``move_duration``,
    ``kp``, ``kd``, ``model``, ``feed_forward``, ``k_tot``, ``mech_ratio``,
    ``gravity_compensation``, ``design``, ``control_rate``, ``sampling_aware``,
    ``delay_steps`` (the torques applied 0..16 control steps late, as in ``simulate``),
    ``observer`` and ``reaction`` (below).

    observer (robots; a joint as :func:`varistiff.one_link_robot`): a
    :class:`varistiff.Observer` with its ``threshold`` given (N m, > 0, one or one per
    joint, ``math.inf``: never; for ``"auto"`` step a calibration run and read
    :meth:`auto_threshold`) runs the
    core's momentum observer at every :meth:`step`, on this controller's model of the
    robot and on the measurement alone (the spring torque from the measured deflection
    and adjuster, or with ``torque="sensor"`` the joint torques given to :meth:`step`,
    docs/safety.md), as ``simulate(..., observer=...)`` does: the same
    measurements give the same residual, detection and commands. Read
    :attr:`residual`, :attr:`residual_filtered` and :attr:`detection` after a step.
    reaction: ``"none"``, ``"stiffness"`` (the softest presets), ``"float"`` (motor torque
    g(q) at the measured q, the motor PD off) or ``"retract"`` (the references moved 0.1
    rad along the residual, held; it replaces a ``reference`` given to :meth:`step`),
    applied from the step after the detecting one (that step's command is the
    controller's own); only with ``observer``. The measurements must come in time order.
    """

    def __init__(self, system: Any, kind: Any = None, **kw: Any):
        self.system = as_system(system)
        self.is_robot = isinstance(self.system, Robot)
        if self.is_robot:
            self._core = _robot_controller(self.system, kind or _RUN["controller"], kw)
            self.n = self.system.n
        else:
            for name in ("observer", "reaction"):
                if name in kw:
                    raise ParameterError(
                        f"{name} is available for robots: step a joint as the one-link "
                        "robot, varistiff.one_link_robot(joint, path), as simulate does",
                        name)
            plant_joint, cj, _ctrl, spec, _dt_ = joint_setup(self.system, kind or _KIND, kw)
            self._core = _core.JointController(
                plant_joint._core, spec, None if cj is None else cj._core
            )
            self.n = 1

    def reset(self) -> None:
        """Clears the controller's memory (warm starts, integrators, delays; the
        observer's integral, band-pass and detection)."""
        self._core.reset()

    # the observer ------------------------------------------------------------------------
    @property
    def has_observer(self) -> bool:
        """Whether the momentum observer runs (``observer=`` given)."""
        return self.is_robot and bool(self._core.has_observer)

    @property
    def residual(self) -> np.ndarray | None:
        """The observer's residual r at the last step (N m, one per joint; tau_ext through
        a first-order lag of gain K_O on an exact model), None without an observer."""
        r = self._core.residual if self.is_robot else None
        return None if r is None else np.asarray(r)

    @property
    def residual_filtered(self) -> np.ndarray | None:
        """The residual the thresholds see at the last step: band-passed where
        ``Observer(band=...)``, else r (N m, one per joint); None without an observer."""
        r = self._core.residual_filtered if self.is_robot else None
        return None if r is None else np.asarray(r)

    @property
    def spring_torque(self) -> np.ndarray | None:
        """The spring torques tau_J the observer used at the last step (N m, one per
        joint, from the measured deflection and adjuster), None without an observer."""
        r = self._core.spring_torque if self.is_robot else None
        return None if r is None else np.asarray(r)

    @property
    def threshold(self) -> np.ndarray | None:
        """The detection thresholds (N m, one per joint), None without an observer."""
        r = self._core.observer_threshold if self.is_robot else None
        return None if r is None else np.asarray(r)

    @property
    def detection(self) -> Detection | None:
        """The first :class:`Detection` since the reset (time, joint from 1, sign), or
        None; the reaction acts from the step after ``detection.t``."""
        d = self._core.detection if self.is_robot else None
        return None if d is None else Detection(float(d[0]), int(d[1]) + 1, float(d[2]),
                                                float(d[3]))

    def auto_threshold(self) -> np.ndarray | None:
        """The automatic thresholds (N m, one per joint) by the core's rule, max(6 rms,
        1.5 peak, 0.05 N m) of the (band-passed) residual over every step since the reset
        (docs/safety.md): step a collision-free calibration run of the motion with
        ``Observer(threshold=math.inf)`` and ``reaction="none"``, then give these to the
        controller of the same motion with contacts, as ``simulate``'s ``"auto"`` does
        (and ``vst_observer_auto_threshold``). None without an observer."""
        t = self._core.auto_threshold() if self.is_robot else None
        return None if t is None else np.asarray(t)

    @property
    def peak_ratio(self) -> float:
        """The largest |r_i| / threshold_i (band-passed) since the reset (0 without an
        observer): the margin left before a detection."""
        return float(self._core.peak_ratio) if self.is_robot else 0.0

    def step(self, measurement: Measurement, reference: Any = None,
             joint_torque: Any = None) -> Command:
        """The command for the control period starting at ``measurement.t``: for the
        reference set at construction sampled at that time (``reference`` None), or
        holding the link angle(s) ``reference`` (rad; one per joint for a robot).
        ``joint_torque``: the measured joint torques (N m, one per joint) at that time,
        required by and only for an observer with ``torque="sensor"`` (from a real
        sensor, or :meth:`Plant.joint_torque`)."""
        if not isinstance(measurement, Measurement):
            raise ParameterError(
                f"measurement = {measurement!r} must be a varistiff.stepping.Measurement",
                "measurement")
        m = measurement
        if self.is_robot:
            q_d = None if reference is None else _vector("reference", reference, self.n)
            tau_j = (None if joint_torque is None
                     else np.ascontiguousarray(_vector("joint_torque", joint_torque, self.n)))
            tau = self._core.step(float(m.t), *(np.ascontiguousarray(a, dtype=float) for a in
                                                (m.theta, m.q, m.sigma, m.dtheta, m.dq)),
                                  q_d=q_d, joint_torque=tau_j)
            return Command(tau, np.asarray(self._core.sigma_d))
        if joint_torque is not None:
            raise ParameterError(
                "joint_torque: a joint's controller has no observer; step the joint as the "
                "one-link robot (vs.one_link_robot)", "joint_torque")
        raw = getattr(m, "_raw", None)
        if raw is None:
            raw = [_finite_float(k, getattr(m, k)) for k in
                   ("t", "theta", "dtheta", "q", "dq", "sigma", "dsigma")]
        q_d = None if reference is None else _finite_float("reference", reference)
        out = self._core.step(raw, q_d)
        return Command(out[0], out[1], dict(zip(_INFO, out[2:], strict=True)))


def _robot_controller(robot: Robot, kind: str, kw: dict[str, Any]):
    """``_core.RobotController`` as ``simulate_robot`` builds its controller."""
    valid = ("preset", "reference", "amplitude", "q0", "q1", "t0", "move_duration", "kp",
             "kd", "model", "feed_forward", "k_tot", "mech_ratio", "gravity_compensation",
             "design", "control_rate", "sampling_aware", "delay_steps", "observer",
             "reaction")
    unknown = sorted(set(kw) - set(valid))
    if unknown:
        raise ParameterError(
            f"unknown keyword {unknown[0]!r}: valid are {', '.join(valid)}", unknown[0])
    if kind not in _ROBOT_CONTROLLERS:
        raise ParameterError(
            f"controller = {kind!r} is not available for robots: valid are "
            + ", ".join(_ROBOT_CONTROLLERS), "controller")
    n = robot.n
    start = _vector("q0", 0.0 if kw.get("q0") is None else kw["q0"], n)
    assert start is not None
    target = _vector("q1", kw.get("q1"), n)
    reference = kw.get("reference", _RUN["reference"])
    if reference == "step" and target is None:
        target = [q + float(kw.get("amplitude", _RUN["amplitude"])) for q in start]
    elif reference == "hold":
        target = None
    elif reference != "step":
        raise ParameterError(
            f"reference = {reference!r} is unknown for robots: valid are step, hold",
            "reference")
    observer, reaction = kw.get("observer"), check_reaction(kw.get("reaction", "none"))
    if observer is not None and not isinstance(observer, Observer):
        raise ParameterError(f"observer = {observer!r} must be a varistiff.Observer", "observer")
    if observer is None and reaction != "none":
        raise ParameterError(f"reaction = {reaction!r} needs an observer", "reaction")
    threshold = None if observer is None else observer.core_threshold(n)
    if observer is not None and threshold is None:
        raise ParameterError(
            "observer threshold = 'auto' needs a collision-free calibration run: step one "
            "with Observer(threshold=math.inf) and give its Controller.auto_threshold() "
            "(N m, > 0, per joint)", "observer.threshold")
    if isinstance(threshold, float):
        threshold = [threshold] * n
    return _core.RobotController(
        str(robot.urdf), [j._core for j in robot.joints],
        robot.sigma_from_fraction(kw.get("preset", _RUN["preset"])), start,
        controller_spec(kind, dict(kw, delay_steps=_delay_steps(kw.get("delay_steps", 0))), n),
        q1=target, t0=float(kw.get("t0", _RUN["t0"])),
        move_duration=float(kw.get("move_duration", _RUN["move_duration"])),
        model=kw.get("model"), control_rate=kw.get("control_rate"),
        observer_gain=None if observer is None else float(observer.gain),
        observer_threshold=threshold,
        observer_band=None if observer is None else observer.band,
        reaction=reaction,
        observer_torque="deflection" if observer is None else observer.torque,
    )


def _delay_steps(v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 0 <= v <= 16:
        raise ParameterError(f"delay_steps = {v!r} must be an integer in [0, 16]",
                             "delay_steps", v if isinstance(v, (int, float)) else None, 0, 16)
    return int(v)
