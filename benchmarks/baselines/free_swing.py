"""Open-loop baselines of the work-precision benchmark (``varistiff bench --precision``):
runs with the controller off, so the integrator's tolerance, not a control tick, sets
the step.

* ``joint_free``: the benchmark cam-roller joint (``model.Joint``, reduced model (6)-(7),
  zero motor torque) released at rest from a deflection ``phi0``; one ``solve_ivp`` run.
* ``planar_2r_free``: the planar 2R arm on linear SEA joints (k, J_theta per joint) released
  at rest with relaxed springs; rigid body from Pinocchio (``crba``, ``nonLinearEffects``)
  on the robot's URDF; one ``solve_ivp`` run.
* ``planar_2r_free_mujoco``: the same arm in MuJoCo through varistiff's actuator plugin
  (``varistiff.mujoco.export_mjcf``, controller none), RK4 / implicitfast / Euler.

Each returns ``(q, cost_s)``: q (links x ticks) at ``t_eval`` and the CPU or wall time of
the integration alone (``clock``: a function returning seconds).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

from .model import Joint, spring


def joint_free(
    joint: Joint,
    phi0: float,
    t_eval: np.ndarray,
    method: str,
    rtol: float,
    atol: float,
    clock: Callable[[], float],
) -> tuple[np.ndarray, float, int]:
    """(q at t_eval (1 x n), cost, nfev) of the joint released from theta = phi0, q = 0."""
    Jt, Jq, sig, ks, rho, R = joint.J_theta, joint.J_q, joint.sigma, joint.k_s, joint.rho, joint.R

    def rhs(_t, x):
        tau = spring(x[0] - x[1], sig, ks, rho, R)[0]
        return [x[2], x[3], -tau / Jt, tau / Jq]

    t0 = clock()
    s = solve_ivp(rhs, (0.0, float(t_eval[-1])), [phi0, 0.0, 0.0, 0.0], method=method,
                  rtol=rtol, atol=atol, t_eval=t_eval)
    cost = clock() - t0
    if not s.success:
        raise RuntimeError(f"solve_ivp {method} failed: {s.message}")
    return s.y[1:2], cost, int(s.nfev)


def planar_2r_free(
    urdf: str,
    k: float,
    J_theta: float,
    q0: np.ndarray,
    t_eval: np.ndarray,
    method: str,
    rtol: float,
    atol: float,
    clock: Callable[[], float],
) -> tuple[np.ndarray, float, int]:
    """(q at t_eval (2 x n), cost, nfev): B theta'' = -tau, M(q) q'' + h(q, q') = tau,
    tau = k (theta - q), from theta = q = q0 at rest."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(urdf)
    data = model.createData()
    n = model.nv

    def rhs(_t, y):
        theta, q, dtheta, dq = y[:n], y[n:2 * n], y[2 * n:3 * n], y[3 * n:]
        tau = k * (theta - q)
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        ddq = np.linalg.solve(m, tau - pin.nonLinearEffects(model, data, q, dq))
        return np.concatenate([dtheta, dq, -tau / J_theta, ddq])

    y0 = np.concatenate([q0, q0, np.zeros(2 * n)])
    t0 = clock()
    s = solve_ivp(rhs, (0.0, float(t_eval[-1])), y0, method=method, rtol=rtol, atol=atol,
                  t_eval=t_eval)
    cost = clock() - t0
    if not s.success:
        raise RuntimeError(f"solve_ivp {method} failed: {s.message}")
    return s.y[n:2 * n], cost, int(s.nfev)


def planar_2r_free_mujoco(
    joint: str,
    q0: np.ndarray,
    t_eval: np.ndarray,
    integrator: str,
    timestep: float,
    clock: Callable[[], float],
) -> tuple[np.ndarray, float, int]:
    """(q at t_eval (2 x n), cost, steps) of the arm in MuJoCo (plugin, controller none,
    springs relaxed at the start: act = 0). ``t_eval`` must be multiples of ``timestep``."""
    import mujoco
    import varistiff.mujoco as vm

    vm.load()
    xml = vm.export_mjcf("planar_2r", joints=joint, reference="hold", timestep=timestep)
    xml = xml.replace('integrator="RK4"', f'integrator="{integrator}"')
    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    d = mujoco.MjData(m)
    d.qpos[:] = q0
    ticks = np.rint(np.asarray(t_eval) / timestep).astype(int)
    out = np.empty((len(q0), len(ticks)))
    done = 0
    t0 = clock()
    for i, k in enumerate(ticks):
        if k > done:
            mujoco.mj_step(m, d, nstep=int(k - done))
            done = int(k)
        out[:, i] = d.qpos
    cost = clock() - t0
    return out, cost, int(ticks[-1])
