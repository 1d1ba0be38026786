"""The plugin's cost (docs/mujoco.md): one mj_step of arm7 with 7 varistiff actuators
(controller none, state-feedback and modal, on the URDF's and on MuJoCo's dynamics) against
7 plain motor actuators, RK4 at 1e-4 s; and
planar_2r for 1 s of simulated time, the plugin (pd) against the MuJoCo-from-Python loop of
`varistiff bench` (bench_arm.mujoco_loop). Figures are printed, never asserted.
Run: python benchmarks/mujoco_plugin.py"""

from __future__ import annotations

import re
import time

import varistiff.mujoco as vm


def _best(fn, repeat=5) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def step_cost(xml: str, nstep: int = 2000) -> float:
    import mujoco

    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    d = mujoco.MjData(m)
    d.qpos[:] = 0.05
    mujoco.mj_step(m, d, nstep=10)
    return _best(lambda: mujoco.mj_step(m, d, nstep=nstep)) / nstep


def main() -> None:
    vm.load()
    plain = vm.export_mjcf("arm7", joints="qa_joint")
    plain = re.sub(r"<extension>.*?</extension>", "", plain, flags=re.S)
    motors = "".join(f'<motor joint="a{i}"/>' for i in range(1, 8))
    plain = re.sub(r"<actuator>.*?</actuator>", f"<actuator>{motors}</actuator>", plain, flags=re.S)
    t_motor = step_cost(plain)
    for controller, dynamics in (
        ("none", "robot"),
        ("state-feedback", "robot"),
        ("state-feedback", "mujoco"),
        ("modal", "robot"),
        ("modal", "mujoco"),
    ):
        xml = vm.export_mjcf(
            "arm7",
            joints="qa_joint",
            controller=controller,
            sampling_aware=controller != "none",
            dynamics=dynamics,
        )
        t_vsa = step_cost(xml)
        label = controller if controller == "none" else f"{controller}, dynamics={dynamics}"
        print(
            f"arm7 mj_step (RK4): 7 varistiff actuators ({label}) {t_vsa * 1e6:.1f} us, "
            f"7 motors {t_motor * 1e6:.1f} us, ratio {t_vsa / t_motor:.2f}"
        )
    import mujoco
    from varistiff.bench.arm import Case, mujoco_loop

    case = Case("planar_2r")
    t_loop = _best(lambda: mujoco_loop(case, 1.0), repeat=1)
    xml = vm.export_mjcf(
        "planar_2r", joints="qa_joint", controller="pd", preset=case.preset, reference="ctrl"
    )
    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT  # the loop's model has none
    d = mujoco.MjData(m)

    def plugin_run():
        mujoco.mj_resetData(m, d)
        mujoco.mj_step(m, d, nstep=10000)

    t_plugin = _best(plugin_run, repeat=3)
    links = mujoco.MjModel.from_xml_path(str(case.robot.urdf))  # the loop's links alone
    links.opt.timestep, links.opt.integrator = 1e-4, mujoco.mjtIntegrator.mjINT_RK4
    dl = mujoco.MjData(links)
    t_links = _best(lambda: mujoco.mj_step(links, dl, nstep=10000), repeat=3)
    print(
        f"planar_2r 1 s: plugin (pd) {t_plugin:.3f} s, MuJoCo-from-Python loop "
        f"{t_loop:.3f} s, speed-up {t_loop / t_plugin:.1f}x; MuJoCo's RK4 of the bare links "
        f"{t_links:.3f} s (the floor of any plugin)"
    )


if __name__ == "__main__":
    main()
