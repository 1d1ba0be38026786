"""The largest MuJoCo timestep at which the plugin's explicit spring keeps the link error
under 1e-4 rad, per built-in joint (docs/mujoco.md): planar_2r released from
q0 = (0.4, -0.3) with the controller off at the stiffest preset, 3 s, against the same
model at 1e-5 s (RK4). Run: python benchmarks/mujoco_timestep.py [RK4|Euler|implicitfast]"""

from __future__ import annotations

import numpy as np
import varistiff as vs
import varistiff.mujoco as vm

JOINTS = tuple(vs.builtin_joints())
STEPS = (1e-5, 5e-5, 1e-4, 2e-4, 2.5e-4, 5e-4, 1e-3)


def run(joint: str, dt: float, integrator: str = "RK4", duration: float = 3.0) -> np.ndarray:
    import mujoco

    xml = vm.export_mjcf("planar_2r", joints=joint, reference="hold", timestep=dt)
    xml = xml.replace('integrator="RK4"', f'integrator="{integrator}"')
    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    d = mujoco.MjData(m)
    d.qpos[:] = (0.4, -0.3)
    n_sub = round(1e-3 / dt)
    out = []
    for _ in range(round(duration / 1e-3)):
        mujoco.mj_step(m, d, nstep=n_sub)
        out.append(d.qpos.copy())
    return np.array(out)


def main() -> None:
    import sys

    integrator = sys.argv[1] if len(sys.argv) > 1 else "RK4"
    vm.load()
    print("integrator", integrator)
    for joint in JOINTS:
        ref = run(joint, STEPS[0])
        row = []
        for dt in STEPS[1:]:
            err = float(np.max(np.abs(run(joint, dt, integrator) - ref)))
            row.append(f"{dt:g}: {err:.1e}")
        print(joint, " | ".join(row), flush=True)


if __name__ == "__main__":
    main()
