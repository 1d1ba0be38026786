"""The plugin's cost (docs/mujoco.md): one mj_step of arm7 with 7 varistiff actuators
(controller none, state-feedback and modal, on the URDF's and on MuJoCo's dynamics) against
7 plain motor actuators, RK4 at 1e-4 s; and
planar_2r for 1 s of simulated time, the plugin (pd) against the MuJoCo-from-Python loop of
`varistiff bench` (bench_arm.mujoco_loop): at the loop's own timestep, and at equal accuracy
(both runs' largest link error at the 1 kHz ticks against `vs.simulate` of the same case,
RK4 at 10 kHz; the plugin under MuJoCo's RK4, Euler and implicitfast at timesteps that
divide the control period; the cheapest plugin run at or below the loop's error). The
plugin side runs the export as it is (planar_2r's: contacts, constraint solver and passive
forces off, none of which it can use; docs/mujoco.md); the loop's model is the URDF's, as a
user loads it. Figures are printed, never asserted.
Run: python benchmarks/mujoco_plugin.py"""

from __future__ import annotations

import re
import time

import varistiff.mujoco as vm


def _best(fn, repeat=5, clock=time.perf_counter) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = clock()
        fn()
        best = min(best, clock() - t)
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
    m = mujoco.MjModel.from_xml_string(xml)  # the export disables contacts (none can occur)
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
        f"{t_loop:.3f} s, speed-up {t_loop / t_plugin:.1f}x; MuJoCo's RK4 of the loop's bare "
        f"links (the URDF's model, every stage on) {t_links:.3f} s"
    )
    flags = re.search(r"<flag [^>]*>", xml)
    print(f"  the export's flags: {flags.group(0) if flags else 'none'} (docs/mujoco.md)")
    equal_accuracy(case, t_loop)
    without_timer(case)


def plugin_ticks(case, timestep: float, duration: float, integrator: str = "RK4"):
    """The case's run (planar_2r, its QA joints, preset, motor PD and step move) through
    the plugin at MuJoCo's ``integrator`` (``RK4``, ``EULER``, ``IMPLICITFAST``) of
    ``timestep`` (s, dividing 1 ms): q at every 1 kHz tick
    (n x T), and the CPU seconds of the same run in one ``mj_step`` call."""
    import mujoco
    import numpy as np

    xml = vm.export_mjcf(
        "planar_2r", joints="qa_joint", controller="pd", preset=case.preset,
        reference="step", q0=list(case.q0), q1=list(case.q1), t0=case.t0,
        move_duration=case.move, timestep=timestep,
    )  # fmt: skip
    m = mujoco.MjModel.from_xml_string(xml)  # as exported: the stages it cannot use are off
    m.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator}")
    d = mujoco.MjData(m)
    sub, ticks = round(1e-3 / timestep), round(duration / 1e-3)
    out = np.empty((case.n, ticks + 1))

    mujoco.mj_resetData(m, d)
    for k in range(ticks + 1):
        out[:, k] = d.qpos
        if k < ticks:
            mujoco.mj_step(m, d, nstep=sub)

    def run():  # the same steps in one call, as a MuJoCo user runs them
        mujoco.mj_resetData(m, d)
        mujoco.mj_step(m, d, nstep=sub * ticks)

    return out, _best(run, repeat=3, clock=time.process_time)


def equal_accuracy(case, t_loop_wall: float, duration: float = 1.0) -> None:
    """The loop against the plugin at equal error (rad, max over the ticks and links)
    against our RK4 at 10 kHz of the same case (CPU time on both sides)."""
    import numpy as np
    from varistiff.bench.arm import mujoco_loop

    q_ref = case.ours(duration).joint("q")
    q_loop = mujoco_loop(case, duration)
    err_loop = float(np.max(np.abs(q_loop - q_ref)))
    t_loop = _best(lambda: mujoco_loop(case, duration), repeat=3, clock=time.process_time)
    print(f"  the loop (RK4 links, Euler springs at 0.1 ms): error {err_loop:.2e} rad, "
          f"{t_loop:.3f} s CPU")  # fmt: skip
    best = None
    for integrator, h in [("RK4", h) for h in (1e-4, 2e-4, 2.5e-4, 5e-4, 1e-3)] + [
        (i, h) for i in ("EULER", "IMPLICITFAST") for h in (1e-4, 2.5e-4, 5e-4, 1e-3)
    ]:
        q, t = plugin_ticks(case, h, duration, integrator)
        err = float(np.max(np.abs(q - q_ref))) if np.all(np.isfinite(q)) else float("inf")
        print(f"  plugin {integrator} {h * 1e3:.2f} ms: error {err:.2e} rad, {t:.4f} s CPU, "
              f"{t_loop / t:.1f}x")  # fmt: skip
        if err <= err_loop and (best is None or t < best[1]):
            best = (f"{integrator} {h * 1e3:.2f} ms", t, err)
    if best is None:
        print("  no plugin run reached the loop's error")
    else:
        print(f"  at equal accuracy (plugin {best[0]}, {best[2]:.2e} rad <= "
              f"{err_loop:.2e}): {t_loop / best[1]:.1f}x the loop")  # fmt: skip


def without_timer(case, duration: float = 1.0) -> None:
    """The equal-accuracy pair again with MuJoCo's timer callback off on both sides: in a
    Python process the mujoco bindings set libmujoco's ``mjcb_time`` (its profiler's clock,
    read at every stage of every evaluation), which a C program does not have; restored
    after. What it costs each side, not a setting of the comparison above."""
    import ctypes
    import os

    import mujoco
    from varistiff.bench.arm import mujoco_loop

    lib = ctypes.CDLL(
        os.path.join(os.path.dirname(mujoco.__file__), f"libmujoco.so.{mujoco.__version__}"),
        mode=ctypes.RTLD_GLOBAL | os.RTLD_NOLOAD,
    )
    cb = ctypes.c_void_p.in_dll(lib, "mjcb_time")
    saved = cb.value
    if saved is None:
        print("  (no mjcb_time set in this process)")
        return
    try:
        cb.value = None
        t_loop = _best(lambda: mujoco_loop(case, duration), repeat=3, clock=time.process_time)
        _, t = plugin_ticks(case, 1e-3, duration)
    finally:
        cb.value = saved
    print(f"  MuJoCo's timer callback (mjcb_time) off on both sides: the loop {t_loop:.3f} s "
          f"CPU, the plugin RK4 1.00 ms {t:.4f} s CPU, {t_loop / t:.1f}x")  # fmt: skip


if __name__ == "__main__":
    main()
