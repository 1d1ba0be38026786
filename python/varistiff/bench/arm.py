"""Arm benchmark: a 7-joint arm with a VSA in every joint, one simulated second at 10 kHz
RK4 with a motor PD at 1 kHz, ours (``vs.simulate``) beside the same loop written in plain
Python on Pinocchio (``pin.aba``) and on MuJoCo (springs applied from Python).

The same computation on every side: the reduced model (6)-(7) per joint,
B ddtheta = tau_m - tau(phi), M(q) ddq + h = tau(phi); QA springs (19)
tau = 2 a e^(-b sigma) sinh(b phi); the decentralised motor PD
tau_m = g(q_d) + kp (theta_d - theta) + kd (dq_d - dtheta), theta_d = q_d + phi(g(q_d))
((22) corrected); every joint moves by ``amplitude`` along the C4 smooth step of
``varistiff.Step``. Ours and the Pinocchio loop agree to rounding (checked before any time
is reported); MuJoCo integrates the links with its own RK4 while the motors are stepped in
Python, so it agrees to the integration error only.

The scheduled controllers (issue 11): the decentralised ("state-feedback") and the modal
(12) at 1 kHz, RK4 at 10 kHz. On the Pinocchio and MuJoCo sides the controller is the very
same: varistiff's controller object ``_core.RobotController`` stepped from Python with
the measured state (``controlled_pinocchio_loop``, ``controlled_mujoco_loop``), while
Pinocchio (``pin.aba``, RK4 in NumPy) or MuJoCo (its RK4) integrate the plant. Agreement
with ``vs.simulate`` is checked before any time is reported.

Needs the ``pin`` and ``mujoco`` packages (the ``bench`` extra); either missing is reported,
not an error.
"""

from __future__ import annotations

import math
import platform
import time
from typing import Any

import numpy as np

import varistiff as vs
from varistiff import _core
from varistiff.sim.robot import SCHEDULED_ROBOT_CONTROLLERS, controller_spec

STEP_COEFFS = (126.0, -420.0, 540.0, -315.0, 70.0)  # u^5 .. u^9 of the C4 smooth step


def smooth_step(t: float, q0: np.ndarray, q1: np.ndarray, t0: float, d: float):
    """q_d and dq_d of the C4 smooth step (an independent copy of the core's)."""
    u = (t - t0) / d
    if u <= 0.0:
        return q0.copy(), np.zeros_like(q0)
    if u >= 1.0:
        return q1.copy(), np.zeros_like(q0)
    s = sum(c * u ** (5 + i) for i, c in enumerate(STEP_COEFFS))
    ds = sum(c * (5 + i) * u ** (4 + i) for i, c in enumerate(STEP_COEFFS))
    return q0 + (q1 - q0) * s, (q1 - q0) * ds / d


class Case:
    """The benchmark case: robot, QA joint parameters, preset, gains, move."""

    def __init__(self, robot_name: str = "arm7", preset: float = 0.5, amplitude: float = 0.2):
        self.robot = vs.robot(robot_name, joints="qa_joint")
        joint = self.robot.joints[0]
        p = joint.element.params()
        self.a, self.b = float(p["a"]), float(p["b"])
        self.B = float(joint.J_theta)
        self.tau_max = float(joint.inertias["tau_theta_max"])
        self.sigma = self.robot.sigma_from_fraction(preset)[0]
        self.preset = preset
        self.kp, self.kd = 2000.0, 50.0
        self.n = self.robot.n
        self.q0 = np.zeros(self.n)
        self.q1 = self.q0 + amplitude
        self.t0, self.move = 0.05, 0.5

    def ours(self, duration: float, controller: str = "pd"):
        """Our run of the case with ``controller`` (``"pd"``, ``"state-feedback"``,
        ``"modal"``) over ``duration`` seconds (> 0): a :class:`~varistiff.RobotResult`."""
        gains = dict(kp=self.kp, kd=self.kd) if controller == "pd" else {}
        return vs.simulate(
            self.robot,
            controller,
            preset=self.preset,
            reference="step",
            q0=list(self.q0),
            q1=list(self.q1),
            t0=self.t0,
            move_duration=self.move,
            duration=duration,
            model="reduced",
            sampling_aware=False,  # the continuous design, as controller() steps it
            **gains,
        )

    def controller(self, kind: str) -> Any:
        """The controller ``kind`` that :meth:`ours` runs, as an object stepped from Python
        (``step(t, theta, q, sigma, dtheta, dq) -> tau_theta``)."""
        pd = kind == "pd"
        return _core.RobotController(
            str(self.robot.urdf),
            [j._core for j in self.robot.joints],
            self.robot.sigma_from_fraction(self.preset),
            list(self.q0),
            controller_spec(kind, {
                "kp": [self.kp] * self.n if pd else None,
                "kd": [self.kd] * self.n if pd else None,
                "sampling_aware": False,  # the continuous design, as ours() runs it
            }, self.n),
            q1=list(self.q1),
            t0=self.t0,
            move_duration=self.move,
            model="reduced",
        )

    def spring(self, phi: np.ndarray) -> np.ndarray:
        """QA spring torque (N m) at deflections ``phi`` (rad) at the case's preset sigma."""
        return 2.0 * self.a * math.exp(-self.b * self.sigma) * np.sinh(self.b * phi)

    def deflection(self, tau: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`spring`: the deflection phi (rad) giving torque ``tau`` (N m)."""
        return np.arcsinh(tau * math.exp(self.b * self.sigma) / (2.0 * self.a)) / self.b


def _pinocchio_plant(case: Case):
    """The Pinocchio model and data of the case's arm."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(case.robot.urdf))
    return pin, model, model.createData()


def _run_on_pinocchio(case: Case, duration: float, law, plant) -> np.ndarray:
    """The plant integrated in NumPy on Pinocchio (``pin.aba``, RK4 at 10 kHz) under
    ``law(t, theta, q, dtheta, dq) -> tau_m`` at 1 kHz; q at every control instant (n x T)."""
    pin, model, data = plant
    n, h, sub = case.n, 1e-4, 10
    theta, q = case.q0.copy(), case.q0.copy()
    dtheta, dq = np.zeros(n), np.zeros(n)
    steps = int(round(duration / 1e-3))
    out = np.empty((n, steps + 1))

    def rhs(th, qq, dth, dqq, tau_m):
        tau = case.spring(th - qq)
        return dth, dqq, (tau_m - tau) / case.B, pin.aba(model, data, qq, dqq, tau)

    for k in range(steps + 1):
        tau_m = law(k * 1e-3, theta, q, dtheta, dq)
        out[:, k] = q
        if k == steps:
            break
        for _ in range(sub):
            k1 = rhs(theta, q, dtheta, dq, tau_m)
            s = [x + 0.5 * h * d for x, d in zip((theta, q, dtheta, dq), k1, strict=True)]
            k2 = rhs(*s, tau_m)
            s = [x + 0.5 * h * d for x, d in zip((theta, q, dtheta, dq), k2, strict=True)]
            k3 = rhs(*s, tau_m)
            s = [x + h * d for x, d in zip((theta, q, dtheta, dq), k3, strict=True)]
            k4 = rhs(*s, tau_m)
            theta, q, dtheta, dq = (
                x + h / 6.0 * (a + 2 * b + 2 * c + d)
                for x, a, b, c, d in zip((theta, q, dtheta, dq), k1, k2, k3, k4, strict=True)
            )
    return out


def _motor_pd(case: Case, gravity):
    """The benchmark's motor PD with the static equivalent theta_d = q_d + phi(g(q_d)),
    ``gravity(q_d)`` from the other library."""

    def law(t, theta, q, dtheta, dq):
        q_d, dq_d = smooth_step(t, case.q0, case.q1, case.t0, case.move)
        g = gravity(q_d)
        theta_d = q_d + case.deflection(g)
        tau_m = g + case.kp * (theta_d - theta) + case.kd * (dq_d - dtheta)
        return np.clip(tau_m, -case.tau_max, case.tau_max)

    return law


def _ours(case: Case, kind: str):
    """Our controller ``kind`` stepped from Python, as a law."""
    ctrl = case.controller(kind)
    sigma = np.full(case.n, case.sigma)
    return lambda t, theta, q, dtheta, dq: ctrl.step(t, theta, q, sigma, dtheta, dq)


def pinocchio_loop(case: Case, duration: float) -> np.ndarray:
    """The plain Python loop on Pinocchio; returns q at every control instant (n x T)."""
    plant = _pinocchio_plant(case)
    pin, model, data = plant
    law = _motor_pd(case, lambda q_d: pin.computeGeneralizedGravity(model, data, q_d))
    return _run_on_pinocchio(case, duration, law, plant)


def controlled_pinocchio_loop(case: Case, duration: float, kind: str) -> np.ndarray:
    """The plant integrated in NumPy on Pinocchio (``pin.aba``, RK4 at 10 kHz) under our
    controller ``kind`` stepped from Python at 1 kHz; returns q at every control instant."""
    return _run_on_pinocchio(case, duration, _ours(case, kind), _pinocchio_plant(case))


def _mujoco_plant(case: Case):
    """The case's arm in MuJoCo (RK4 at 10 kHz, no joint damping or armature)."""
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(case.robot.urdf))
    m.opt.timestep = 1e-4
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    m.dof_damping[:] = 0.0
    m.dof_armature[:] = 0.0
    return mujoco, m, mujoco.MjData(m)


def _run_on_mujoco(case: Case, duration: float, law, plant) -> np.ndarray:
    """The links in MuJoCo (its RK4 at 10 kHz), springs and motors (semi-implicit Euler)
    from Python, under ``law`` at 1 kHz; q at every control instant (n x T)."""
    mujoco, m, d = plant
    n = case.n
    theta, dtheta = case.q0.copy(), np.zeros(n)
    steps = int(round(duration / 1e-3))
    out = np.empty((n, steps + 1))
    for k in range(steps + 1):
        tau_m = law(k * 1e-3, theta, d.qpos.copy(), dtheta, d.qvel.copy())
        out[:, k] = d.qpos
        if k == steps:
            break
        for _ in range(10):
            tau = case.spring(theta - d.qpos)
            d.qfrc_applied[:] = tau
            dtheta += 1e-4 * (tau_m - tau) / case.B
            theta += 1e-4 * dtheta
            mujoco.mj_step(m, d)
    return out


def controlled_mujoco_loop(case: Case, duration: float, kind: str) -> np.ndarray:
    """The links in MuJoCo (its RK4 at 10 kHz), springs and motors (semi-implicit Euler)
    from Python, under our controller ``kind`` stepped at 1 kHz; q at every control
    instant."""
    return _run_on_mujoco(case, duration, _ours(case, kind), _mujoco_plant(case))


def mujoco_loop(case: Case, duration: float) -> np.ndarray:
    """The same arm in MuJoCo (links, RK4 at 10 kHz), springs and motors from Python
    (motor states by semi-implicit Euler); returns q at every control instant."""
    plant = _mujoco_plant(case)
    mujoco, m, d = plant

    def gravity(q_d):  # MuJoCo's bias force at q_d and zero velocity: gravity only
        qpos, qvel = d.qpos.copy(), d.qvel.copy()
        d.qpos[:], d.qvel[:] = q_d, 0.0
        mujoco.mj_forward(m, d)
        g = d.qfrc_bias.copy()
        d.qpos[:], d.qvel[:] = qpos, qvel
        return g

    return _run_on_mujoco(case, duration, _motor_pd(case, gravity), plant)


def _best_of(fn, repeat: int, clock=time.perf_counter) -> float:
    best = math.inf
    for _ in range(repeat):
        t = clock()
        fn()
        best = min(best, clock() - t)
    return best


def _against(report: dict[str, Any], name: str, loop, case: Case, duration: float,
             q_ours: np.ndarray, timer) -> None:
    """Adds the baseline ``loop``'s agreement with our q (rad, max over the run), its cost
    per simulated second and its ratio to ours to ``report`` under ``name``; or, when its
    package is missing, ``report[name]`` saying so."""
    try:
        q = loop(case, duration)
        report[f"{name}_agreement_q"] = float(np.max(np.abs(q - q_ours)))
        report[f"{name}_loop_s_per_sim_s"] = (
            _best_of(lambda: loop(case, duration), 1, timer) / duration
        )
        report[f"ratio_{name}_over_ours"] = (
            report[f"{name}_loop_s_per_sim_s"] / report["ours_s_per_sim_s"]
        )
    except ImportError as exc:
        report[name] = f"not installed: {exc}"


def run(quick: bool = False, clock: str = "cpu") -> dict[str, Any]:
    """Times one simulated second (``quick``: 0.2 s) on every side; JSON-able result.
    ``clock``: ``"cpu"`` (process CPU time, robust when other jobs share the cores) or
    ``"wall"``."""
    timer = time.process_time if clock == "cpu" else time.perf_counter
    duration = 0.2 if quick else 1.0
    case = Case()
    ours = case.ours(duration)
    q_ours = ours.joint("q")
    report: dict[str, Any] = {
        "machine": f"{platform.machine()}, {platform.processor() or platform.system()}, "
        f"Python {platform.python_version()}",
        "robot": case.robot.name,
        "n": case.n,
        "simulated_s": duration,
        "clock": clock,
        "ours_s_per_sim_s": _best_of(lambda: case.ours(duration), 3 if quick else 5, timer)
        / duration,
    }
    for name, loop in (("pinocchio", pinocchio_loop), ("mujoco", mujoco_loop)):
        _against(report, name, loop, case, duration, q_ours, timer)
    if "pinocchio_agreement_q" in report:
        report["ok"] = report["pinocchio_agreement_q"] < 1e-8
    report["scheduled"] = {}
    sched = Case(**SCHEDULED_CASE)
    report["scheduled_case"] = SCHEDULED_CASE
    for kind in SCHEDULED:
        res = scheduled(sched, kind, duration, 3 if quick else 5, timer)
        report["scheduled"][kind] = res
        report["ok"] = bool(report.get("ok", True) and res.get("ok", True))
    return report


#: The scheduled controllers of issue 11 timed beside the PD, and their case: a 0.1 rad
#: move at the 50 % preset. With 0.2 rad the scheduled designs ask arm7's shoulder for
#: more torque than the QA spring holds at 50 % (an InfeasibleError stops the run); at the
#: stiffest preset their high gains saturate the motors (100 N m), and in saturation the
#: loop amplifies rounding differences (Pinocchio's ABA against ours, ~1e-16) up to 5e-4 rad
#: within 0.1 s, so no side agrees with another to rounding there.
#: The scheduled robot controllers (the core's kinds whose gains are designed every step).
SCHEDULED = SCHEDULED_ROBOT_CONTROLLERS
SCHEDULED_CASE = {"preset": 0.5, "amplitude": 0.1}

#: Agreement of the Pinocchio loop under our controller with ``vs.simulate`` (rad): the
#: same controller and the same RK4 on the same dynamics, so rounding only.
AGREEMENT = 1e-8


def scheduled(case: Case, kind: str, duration: float, repeat: int, timer) -> dict[str, Any]:
    """One scheduled controller ``kind`` on every side: agreement first, then times."""
    ours = case.ours(duration, kind)
    q_ours = ours.joint("q")
    res: dict[str, Any] = {
        "completed": ours.completed,
        "ours_s_per_sim_s": _best_of(lambda: case.ours(duration, kind), repeat, timer)
        / duration,
    }
    loops = (("pinocchio", controlled_pinocchio_loop), ("mujoco", controlled_mujoco_loop))
    for side, loop in loops:
        try:
            q = loop(case, duration, kind)
        except ImportError as exc:
            res[side] = f"not installed: {exc}"
            continue
        res[f"{side}_agreement_q"] = float(np.max(np.abs(q - q_ours)))
        res[f"{side}_loop_s_per_sim_s"] = (
            _best_of(lambda loop=loop: loop(case, duration, kind), 1, timer) / duration
        )
        res[f"ratio_{side}_over_ours"] = (
            res[f"{side}_loop_s_per_sim_s"] / res["ours_s_per_sim_s"]
        )
    res["ok"] = ours.completed
    if "pinocchio_agreement_q" in res:
        res["ok"] = ours.completed and res["pinocchio_agreement_q"] < AGREEMENT
    return res


def print_report(res: dict[str, Any]) -> None:
    """A rich table of :func:`run`'s result."""
    from rich.console import Console
    from rich.table import Table

    t = Table(title=f"{res['robot']} ({res['n']} VSA joints), per simulated second, "
              f"{res['clock']} clock; {res['machine']}")
    for col in ("side", "s per simulated s", "ours faster by", "max |q - q_ours| (rad)"):
        t.add_column(col)
    blocks = [("motor PD", res)] + [
        (kind, r) for kind, r in res.get("scheduled", {}).items()
    ]
    for name, r in blocks:
        t.add_row(f"varistiff, {name}", f"{r['ours_s_per_sim_s']:.4f}", "1", "-")
        for side in ("pinocchio", "mujoco"):
            key = f"{side}_loop_s_per_sim_s"
            if key in r:
                t.add_row(f"  {side} loop (Python)", f"{r[key]:.4f}",
                          f"{r[f'ratio_{side}_over_ours']:.1f}x",
                          f"{r[f'{side}_agreement_q']:.1e}")
            else:
                t.add_row(f"  {side} loop (Python)", r.get(side, "n/a"), "-", "-")
    Console().print(t)
