"""The contact scenario: planar_2r swings its first joint through a fixed box placed in its
path, under the plugin's controllers and at two presets. What it measures per case: the
peak contact normal force (N, every physics step), the impulse over the 0.3 s after the
first contact (N s), the mean force while pushing on the box in the last 0.5 s (N), the
energy of the arm (links, motors, springs; from the start) 0.1 s after the first contact
and at the end (J), and the largest link error against q_d (rad). :func:`run` with
``out`` writes contact.json, a plot of contact force and link error, and (where a GL
context exists) a rendered frame. The move (0.6 rad in 1 s) is one the softest preset's
spring can follow, so that no controller step fails (a failing step holds its command).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from varistiff.bench_arm import smooth_step
from varistiff.robot import robot

from . import load, spring_potential
from .export import Obstacle, export_mjcf

#: The box in planar_2r's path: its tip reaches it at q1 about 0.36 rad.
BOX = Obstacle(pos=(-0.40, 0.0, -0.93), size=(0.1, 0.4, 0.1))
Q1 = (0.6, 0.0)  # the commanded move of joints 1 and 2 (rad), past the box


@dataclass(frozen=True)
class ContactCase:
    """One run's figures (see the module docstring)."""

    controller: str
    preset: float
    joint: str
    peak_force: float
    impulse: float
    pushing_force: float
    first_contact: float
    energy_after: float
    energy_end: float
    max_link_error: float


def run_case(
    controller: str,
    preset: float,
    joint: str = "vs_joint",
    *,
    duration: float = 2.0,
    timestep: float = 1e-4,
    t0: float = 0.2,
    move_duration: float = 1.0,
    record: bool = False,
) -> tuple[ContactCase, dict[str, np.ndarray]]:
    """Runs one case in MuJoCo with the plugin (loaded by the caller); returns its figures
    and, with ``record``, the time series (t, contact force, link errors)."""
    import mujoco

    arm = robot("planar_2r", joints=joint)
    xml = export_mjcf(
        arm,
        controller=controller,
        preset=preset,
        reference="step",
        q1=list(Q1),
        t0=t0,
        move_duration=move_duration,
        timestep=timestep,
        obstacles=[BOX],
    )
    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    d = mujoco.MjData(m)
    box = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "obstacle0")
    n_sub = round(1e-3 / timestep)
    steps = round(duration / 1e-3)
    t = np.arange(steps + 1) * 1e-3
    force = np.zeros(steps + 1)
    energy = np.zeros(steps + 1)
    err = np.zeros((steps + 1, arm.n))
    f6 = np.zeros(6)
    # the step reference, to measure the link error against
    q_goal = np.array(Q1)
    q_d = np.array([smooth_step(tk, 0.0 * q_goal, q_goal, t0, move_duration)[0] for tk in t])
    fine = np.zeros(steps * n_sub)  # the force at every physics step
    for k in range(steps + 1):
        mujoco.mj_forward(m, d)
        force[k] = _box_force(mujoco, m, d, box, f6)
        e = d.energy[0] + d.energy[1] + float(spring_potential(m, d).sum())
        for i, jt in enumerate(arm.joints):
            e += 0.5 * jt.J_theta * d.act[2 * i + 1] ** 2
        energy[k] = e
        err[k] = d.qpos - q_d[k]
        if k == steps:
            break
        for j in range(n_sub):
            mujoco.mj_step(m, d)
            # every physics step: the impulse, and a peak the 1 ms log would miss
            mujoco.mj_forward(m, d)
            fine[k * n_sub + j] = _box_force(mujoco, m, d, box, f6)
    touching = np.nonzero(fine > 0)[0]
    first = float((touching[0] + 1) * timestep) if touching.size else float("nan")
    impulse = 0.0
    if touching.size:
        window = fine[touching[0] : touching[0] + round(0.3 / timestep)]
        impulse = float(window.sum() * timestep)
    pushing = float(fine[-round(0.5 / timestep) :].mean())
    energy = energy - energy[0]  # from the start, at rest (J)
    after = float(np.interp(first + 0.1, t, energy)) if touching.size else float("nan")
    case = ContactCase(
        controller=controller,
        preset=float(preset),
        joint=joint,
        peak_force=float(fine.max()),
        impulse=impulse,
        pushing_force=pushing,
        first_contact=first,
        energy_after=after,
        energy_end=float(energy[-1]),
        max_link_error=float(np.max(np.abs(err))),
    )
    series = {"t": t, "force": force, "energy": energy, "error": err} if record else {}
    return case, series


def _box_force(mujoco, m, d, box: int, f6: np.ndarray) -> float:
    f = 0.0
    for c in range(d.ncon):
        con = d.contact[c]
        if box in (con.geom1, con.geom2):
            mujoco.mj_contactForce(m, d, c, f6)
            f += f6[0]
    return f


def run(
    cases: Sequence[tuple[str, float]] = (
        ("pd", 1.0),
        ("state-feedback", 1.0),
        ("modal", 1.0),
        ("pd", 0.1),
        ("state-feedback", 0.1),
        ("modal", 0.1),
    ),
    joint: str = "qa_joint",
    out: str | Path | None = None,
    duration: float = 2.0,
) -> dict[str, Any]:
    """All cases; with ``out``, writes contact.json, contact.png and frame.png (or a note
    why no frame was rendered) there."""
    load()
    results, series = [], {}
    for controller, preset in cases:
        case, s = run_case(controller, preset, joint, duration=duration, record=out is not None)
        results.append(asdict(case))
        series[(controller, preset)] = s
    report: dict[str, Any] = {"joint": joint, "box": asdict(BOX), "q1": Q1, "cases": results}
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        _plot(series, out / "contact.png")
        report["frame"] = _frame(joint, out / "frame.png")
        import json

        (out / "contact.json").write_text(json.dumps(report, indent=2) + "\n")
    return report


def _plot(series: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    for (controller, preset), s in series.items():
        label = f"{controller}, preset {preset:g}"
        a.plot(s["t"], s["force"], label=label)
        b.plot(s["t"], s["error"][:, 0], label=label)
    a.set_ylabel("contact force (N)")
    b.set_ylabel("link 1 error q - q_d (rad)")
    b.set_xlabel("t (s)")
    a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _frame(joint: str, path: Path) -> str:
    """Renders the arm against the box offscreen; returns the file, or why not."""
    try:
        import mujoco

        xml = export_mjcf("planar_2r", joints=joint, obstacles=[BOX], floor=False)
        m = mujoco.MjModel.from_xml_string(xml)
        d = mujoco.MjData(m)
        d.qpos[:] = (0.36, 0.0)  # the tip at the box
        mujoco.mj_forward(m, d)
        with mujoco.Renderer(m, 480, 640) as r:
            cam = mujoco.MjvCamera()
            cam.lookat[:] = (-0.4, 0.0, -0.5)
            cam.distance, cam.azimuth, cam.elevation = 2.2, 90.0, 0.0
            r.update_scene(d, camera=cam)
            pixels = r.render()
        import matplotlib.pyplot as plt

        plt.imsave(path, pixels)
        return str(path)
    except Exception as exc:  # no GL context (EGL/OSMesa) on this machine
        return f"not rendered: {type(exc).__name__}: {exc}"
