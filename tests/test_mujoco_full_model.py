"""The MuJoCo plugin's full model (4) (``model="full"``, docs/mujoco.md): the motor's
momentum as actuator state, the deflection armature on the link.

`varistiff simulate --robot --model full` integrates the same ODE in the core (theta's
acceleration eliminated through an articulated-body pass with armature). MuJoCo integrates
it as (q, p_theta), with the joint's armature a(0) and the rest of a(phi) on the last qacc,
so the two agree within 1e-4 rad but not to rounding; the energy of the full model (its
kinetic energy has the deflection inertia J_phi dphi^2 / 2) is conserved with the
controller off.
"""

from __future__ import annotations

import numpy as np
import pytest
import varistiff as vs
from varistiff.sim.robot import robot, simulate_robot

from tests.test_mujoco_plugin import _own_directory, plugin  # noqa: F401 (fixtures)

mujoco = pytest.importorskip("mujoco")

DT, CONTROL_DT, DURATION = 1e-4, 1e-3, 2.0


def _export(name, joint, controller, q1, model="full"):
    return vs.mujoco.export_mjcf(
        name, joints=joint, controller=controller, reference="hold" if q1 is None else "step",
        q1=q1, timestep=DT, control_rate=1.0 / CONTROL_DT, model=model,
        sampling_aware=controller in ("state-feedback", "modal"),
    )  # fmt: skip


def _run(xml, q0, energy=False):
    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    if energy:
        m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    d = mujoco.MjData(m)
    d.qpos[:] = q0
    n_sub, steps = round(CONTROL_DT / DT), round(DURATION / CONTROL_DT)
    q, dq, act, e = (np.empty((steps + 1, k)) for k in (m.nv, m.nv, m.na, 2))
    mujoco.mj_forward(m, d)
    for k in range(steps + 1):
        q[k], dq[k], act[k], e[k] = d.qpos, d.qvel, d.act, d.energy
        if k < steps:
            mujoco.mj_step(m, d, nstep=n_sub)
    return q, dq, act, e


CASES = [
    ("planar_2r", "vs_joint", "none"),
    ("planar_2r", "vs_joint", "modal"),
    ("planar_2r", "qa_joint", "none"),
    ("arm7", "vs_joint", "state-feedback"),
    ("arm7", "qa_joint", "pd"),
]
MOVES = {
    "planar_2r": ([0.4, -0.3], [0.4, -0.3]),
    "arm7": ([0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05], [0.2, -0.2] * 3 + [0.2]),
}


@pytest.mark.parametrize(("name", "joint", "controller"), CASES)
def test_full_model_agrees_with_varistiff_simulate(plugin, name, joint, controller):  # noqa: F811
    start, target = MOVES[name]
    n = len(start)
    q0, q1 = (start, None) if controller == "none" else ([0.0] * n, target)
    q_mj = _run(_export(name, joint, controller, q1), q0)[0]
    res = simulate_robot(
        robot(name, joints=joint), controller, reference="hold" if q1 is None else "step",
        q0=q0, q1=q1, t0=0.5, move_duration=0.5, duration=DURATION, model="full",
        control_rate=1.0 / CONTROL_DT, physics_rate=1.0 / DT,
        sampling_aware=controller in ("state-feedback", "modal"),
    )  # fmt: skip
    assert res.completed, res.error
    assert max(np.ptp(res[f"q_{i + 1}"]) for i in range(n)) > 0.1  # it moved
    err = max(np.max(np.abs(q_mj[:, i] - res[f"q_{i + 1}"])) for i in range(n))
    assert err < 1e-9, err  # measured 1e-15 (QA) to 1e-11 rad (the cam: a(phi) explicit)
    if controller == "none":
        # and the model is the full one: the reduced model's run differs by far more
        q_red = _run(_export(name, joint, controller, q1, model="reduced"), q0)[0]
        gap = max(np.max(np.abs(q_red[:, i] - res[f"q_{i + 1}"])) for i in range(n))
        assert gap > 100 * max(err, 1e-7), (gap, err)


@pytest.mark.parametrize("joint", ["vs_joint", "qa_joint"])
def test_full_model_conserves_energy_with_the_controller_off(plugin, joint):  # noqa: F811
    """E = the links' kinetic energy (MuJoCo's, without the armature it adds) + per joint
    J_theta dtheta^2 / 2 + J_phi dphi^2 / 2 + the spring's potential + gravity's, with
    dtheta = (p_theta + J_phi dq) / (J_theta + J_phi)."""
    q, dq, act, e = _run(_export("planar_2r", joint, "none", None), [0.6, -0.5], energy=True)
    arm = robot("planar_2r", joints=joint)
    sigma = arm.sigma_from_fraction(1.0)
    total = e[:, 0] + e[:, 1]  # MuJoCo's potential and kinetic energy (armature a(0) in)
    for i, jt in enumerate(arm.joints):
        phi, p, v = act[:, 2 * i], act[:, 2 * i + 1], dq[:, i]
        b, s = jt.J_theta, float(sigma[i])
        a0 = jt._core.deflection_armature(0.0, s)
        a = np.array([jt._core.deflection_armature(x, s) for x in phi])
        j_phi = a * b / (b - a)  # from a = J_phi B / (B + J_phi)
        dtheta = (p + j_phi * v) / (b + j_phi)
        total += (
            0.5 * b * dtheta**2 + 0.5 * j_phi * (dtheta - v) ** 2 - 0.5 * a0 * v**2
            + jt.element.potential(phi, s)
        )  # fmt: skip
    swing = np.ptp(e[:, 1])
    assert swing > 0.5
    drift = np.max(np.abs(total - total[0]))
    assert drift < 1e-3 * swing, (drift, swing)
