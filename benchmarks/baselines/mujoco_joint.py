"""Baseline MuJoCo model of the same two-inertia joint.

Two bodies on the world z axis, each with one hinge (``theta``: motor, ``q``: link) and
rotational inertia J about it (mass 1 kg on the axis, diaginertia J J J), no gravity, no geoms,
no contacts, no joint damping/armature. The nonlinear spring and the motor torque are applied
from Python through ``qfrc_applied`` before every ``mj_step`` (timestep 1e-4 s, 10 kHz):

    qfrc_applied = (u - tau(phi), tau(phi)),   phi = theta - q

i.e. the spring is a zero-order hold over one 0.1 ms step and MuJoCo's default (semi-implicit)
Euler integrator advances the state.

``simulate_pd``: motor PD u = kp (q_d - theta) - kd theta', recomputed every 10 kHz step.
``simulate_scheduled``: controller (12) with per-step gain design, recomputed every 10th step
(1 kHz ZOH), exactly the law of ``scipy_closed_loop.control_law``.
``simulate_scheduled_passive``: the same controller with the spring inside MuJoCo's step
(``mjcb_passive``), so MuJoCo's RK4 integrates it to fourth order.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import mujoco
import numpy as np

from .model import Scenario, analytic_gains, spring
from .scipy_closed_loop import SIGNALS, control_law, make_designer
from .scipy_slsqp import SlsqpScheduler


def mjcf(J_theta: float = 0.5, J_q: float = 0.5, timestep: float = 1e-4) -> str:
    """The MJCF string of the joint."""
    return f"""
<mujoco model="vsa_two_inertia">
  <option timestep="{timestep!r}" gravity="0 0 0" integrator="Euler"/>
  <worldbody>
    <body name="motor">
      <joint name="theta" type="hinge" axis="0 0 1" damping="0" armature="0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="{J_theta!r} {J_theta!r} {J_theta!r}"/>
    </body>
    <body name="link">
      <joint name="q" type="hinge" axis="0 0 1" damping="0" armature="0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="{J_q!r} {J_q!r} {J_q!r}"/>
    </body>
  </worldbody>
</mujoco>
"""


def _model(sc: Scenario, timestep: float):
    m = mujoco.MjModel.from_xml_string(mjcf(sc.joint.J_theta, sc.joint.J_q, timestep))
    return m, mujoco.MjData(m)


def _steps(sc: Scenario, timestep: float) -> tuple[int, int]:
    n = int(round(sc.duration / timestep))
    sub = int(round(sc.dt_control / timestep))
    if abs(sub * timestep - sc.dt_control) > 1e-12:
        raise ValueError("dt_control must be a multiple of the MuJoCo timestep")
    return n, sub


def simulate_pd(
    scenario: Scenario | None = None,
    *,
    kp: float | None = None,
    kd: float | None = None,
    timestep: float = 1e-4,
) -> dict:
    """Motor PD at every MuJoCo step (no vibration damping, cf. the paper's Fig. 14).

    kp, kd default to the analytic design's kp, kd at phi = 0. Returns arrays t, theta, q,
    dtheta, dq, tau, u sampled every ``dt_control`` (k = 0..N), ``kp``/``kd`` used, ``wall_s``,
    ``wall_per_sim_s``.
    """
    sc = scenario or Scenario()
    j = sc.joint
    if kp is None or kd is None:
        g0 = analytic_gains(j.k_phi(0.0), j.J_theta, j.J_q, sc.r, sc.r2, sc.xi)
        kp = g0[0] if kp is None else kp
        kd = g0[1] if kd is None else kd
    m, d = _model(sc, timestep)
    n, sub = _steps(sc, timestep)
    nrec = n // sub + 1
    rec = {k: np.empty(nrec) for k in ("t", "theta", "q", "dtheta", "dq", "tau", "u")}
    qpos, qvel, frc = d.qpos, d.qvel, d.qfrc_applied
    sig, k_s, rho, R = j.sigma, j.k_s, j.rho, j.R
    q_ref = sc.q_ref
    step = mujoco.mj_step
    t_wall = time.perf_counter()
    for i in range(n + 1):
        t = i * timestep
        theta, q = qpos[0], qpos[1]
        tau = spring(theta - q, sig, k_s, rho, R)[0]
        u = kp * (q_ref(t) - theta) - kd * qvel[0]
        if i % sub == 0:
            k = i // sub
            rec["t"][k] = t
            rec["theta"][k], rec["q"][k] = theta, q
            rec["dtheta"][k], rec["dq"][k] = qvel[0], qvel[1]
            rec["tau"][k], rec["u"][k] = tau, u
        if i == n:
            break
        frc[0] = u - tau
        frc[1] = tau
        step(m, d)
    wall = time.perf_counter() - t_wall
    rec.update(kp=kp, kd=kd, wall_s=wall, wall_per_sim_s=wall / sc.duration)
    return rec


def simulate_scheduled(
    scenario: Scenario | None = None,
    *,
    designer: str | Callable = "slsqp",
    timestep: float = 1e-4,
) -> dict:
    """Scheduled controller (12) from Python at 1 kHz (ZOH), spring at every 10 kHz step.

    Same output as ``scipy_closed_loop.simulate`` (arrays t, theta, q, dtheta, dq, tau, k_phi,
    u, kp, kd, kt, ks at the control instants; ``wall_s``, ``wall_per_sim_s``).
    """
    sc = scenario or Scenario()
    j = sc.joint
    design = make_designer(sc, designer)
    m, d = _model(sc, timestep)
    n, sub = _steps(sc, timestep)
    nrec = n // sub + 1
    rec = {k: np.empty(nrec) for k in SIGNALS}
    qpos, qvel, frc = d.qpos, d.qvel, d.qfrc_applied
    sig, k_s, rho, R = j.sigma, j.k_s, j.rho, j.R
    step = mujoco.mj_step
    u = 0.0
    t_wall = time.perf_counter()
    for i in range(n + 1):
        theta, q = qpos[0], qpos[1]
        if i % sub == 0:
            k = i // sub
            t = k * sc.dt_control
            x = (theta, q, qvel[0], qvel[1])
            u, tau, K, g = control_law(x, t, sc, design)
            rec["t"][k] = t
            rec["theta"][k], rec["q"][k], rec["dtheta"][k], rec["dq"][k] = x
            rec["tau"][k], rec["k_phi"][k], rec["u"][k] = tau, K, u
            rec["kp"][k], rec["kd"][k], rec["kt"][k], rec["ks"][k] = g
        else:
            tau = spring(theta - q, sig, k_s, rho, R)[0]
        if i == n:
            break
        frc[0] = u - tau
        frc[1] = tau
        step(m, d)
    wall = time.perf_counter() - t_wall
    rec.update(wall_s=wall, wall_per_sim_s=wall / sc.duration)
    if isinstance(design, SlsqpScheduler):
        rec["designer"] = {"calls": design.calls, "fails": design.fails}
    return rec


def simulate_scheduled_passive(
    scenario: Scenario | None = None,
    *,
    integrator: str = "RK4",
    timestep: float = 1e-4,
    designer: str | Callable = "analytic",
) -> dict:
    """As ``simulate_scheduled``, but the spring is a passive force of MuJoCo's own step
    (``mjcb_passive``, a Python callback MuJoCo calls at every evaluation of the
    dynamics): with ``integrator="RK4"`` the spring is inside MuJoCo's RK4 (fourth order),
    with ``"implicitfast"`` or ``"Euler"`` it is explicit (first order: MuJoCo's implicit
    step does not see a callback's stiffness). The motor command of controller (12) is
    held over each control period (``qfrc_applied``), recomputed at 1 kHz.

    Returns arrays t, q, theta at the control instants, ``wall_s``, ``wall_per_sim_s``,
    ``callbacks`` (spring evaluations).
    """
    sc = scenario or Scenario()
    j = sc.joint
    design = make_designer(sc, designer)
    m, d = _model(sc, timestep)
    m.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
    n, sub = _steps(sc, timestep)
    nrec = n // sub + 1
    rec = {k: np.empty(nrec) for k in ("t", "theta", "q", "dtheta", "dq", "u")}
    sig, k_s, rho, R = j.sigma, j.k_s, j.rho, j.R
    calls = [0]

    def passive(_m, dd) -> None:
        tau = spring(dd.qpos[0] - dd.qpos[1], sig, k_s, rho, R)[0]
        dd.qfrc_passive[0] -= tau
        dd.qfrc_passive[1] += tau
        calls[0] += 1

    qpos, qvel, frc = d.qpos, d.qvel, d.qfrc_applied
    step = mujoco.mj_step
    previous = mujoco.get_mjcb_passive()
    mujoco.set_mjcb_passive(passive)
    try:
        t_wall = time.perf_counter()
        for k in range(nrec):
            t = k * sc.dt_control
            x = (qpos[0], qpos[1], qvel[0], qvel[1])
            u = control_law(x, t, sc, design)[0]
            rec["t"][k] = t
            rec["theta"][k], rec["q"][k], rec["dtheta"][k], rec["dq"][k] = x
            rec["u"][k] = u
            if k == nrec - 1:
                break
            frc[0] = u
            step(m, d, nstep=sub)
        wall = time.perf_counter() - t_wall
    finally:
        mujoco.set_mjcb_passive(previous)
    rec.update(wall_s=wall, wall_per_sim_s=wall / sc.duration, callbacks=calls[0])
    return rec
