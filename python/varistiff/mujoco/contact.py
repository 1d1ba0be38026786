"""The contact scenario: a robot moves a joint through a fixed box placed in its path,
under the plugin's controllers and at two presets (docs/mujoco.md, "Contacts").

* ``planar_2r`` swings its first joint from 0 to 0.6 rad (from 0.2 s, lasting 1 s); its
  tip reaches the box at about 0.36 rad.
* ``arm7`` starts at rest in a pose with its forearm leant and its wrist bent back
  horizontal, q0 = (0, 0, 0, -0.3, 0, 1.25, 0) (every spring preloaded to hold gravity there,
  :func:`varistiff.mujoco.start_at`), and turns its base joint a1 from 0 to 0.9 rad (from
  0.2 s, lasting 1 s); the wrist sweeps into the box at about 0.5 rad. Its scheduled
  designs are sampling-aware (the continuous design's sampled loop is unstable at arm7's
  stiff wrists, docs/control.md Sec. 8).

What it measures per case: the peak contact normal force (N, every physics step), the
impulse over the 0.3 s after the first contact (N s), the mean force while pushing on the
box in the last 0.5 s (N), the energy of the arm (links, motors, springs; from the start)
0.1 s after the first contact and at the end (J), and the largest link error against q_d
(rad). :func:`run` with ``out`` writes contact.json, a plot of contact force and link
error, and (where a GL context exists) a rendered frame. Each move is one the softest
preset's springs can follow, so that no controller step fails (a failing step holds its
command).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from varistiff.bench.arm import smooth_step
from varistiff.errors import ParameterError
from varistiff.files.jsonio import dumps
from varistiff.model.observer import Observer, require_deflection
from varistiff.sim.robot import SCHEDULED_ROBOT_CONTROLLERS, robot

from . import load, observer_state, spring_potential, start_at
from .export import PLUGIN_REACTIONS, Obstacle, export_mjcf


@dataclass(frozen=True)
class Scenario:
    """One robot's contact scenario: the box, the start q0 (at rest, springs holding
    gravity) and the step reference to q1 from t0 lasting ``move_duration`` (s), the
    joint that moves into the box (``moving``, from 0), the presets compared (stiffest,
    softest), whether the scheduled designs are sampling-aware, and the rendered frame
    (the pose at the box, the camera's lookat, distance, azimuth and elevation)."""

    robot: str
    box: Obstacle
    q0: tuple[float, ...]
    q1: tuple[float, ...]
    moving: int
    t0: float = 0.2
    move_duration: float = 1.0
    joint: str = "qa_joint"
    presets: tuple[float, float] = (1.0, 0.1)
    sampling_aware: bool = False
    frame_pose: tuple[float, ...] = ()
    camera: tuple[tuple[float, float, float], float, float, float] = ((0, 0, 0), 2.0, 90, 0)


#: The box in planar_2r's path: its tip reaches it at q1 about 0.36 rad.
BOX = Obstacle(pos=(-0.40, 0.0, -0.93), size=(0.1, 0.4, 0.1))
Q1 = (0.6, 0.0)  # the commanded move of joints 1 and 2 (rad), past the box

#: arm7's start: forearm leant by a4, wrist bent back horizontal by a6 (gravity at most
#: 5.3 N m on a joint, which the softest preset's springs hold).
ARM7_Q0 = (0.0, 0.0, 0.0, -0.3, 0.0, 1.25, 0.0)
#: the box beside arm7's wrist: its face y = -0.15 m, the wrist's capsules reach it at
#: a1 about 0.5 rad; wide and tall enough that a soft arm pushed aside keeps touching it.
ARM7_BOX = Obstacle(pos=(-0.05, -0.3, 1.15), size=(0.7, 0.3, 0.5))

SCENARIOS: dict[str, Scenario] = {
    "planar_2r": Scenario(
        robot="planar_2r",
        box=BOX,
        q0=(0.0, 0.0),
        q1=Q1,
        moving=0,
        frame_pose=(0.36, 0.0),
        camera=((-0.4, 0.0, -0.5), 2.2, 90.0, 0.0),
    ),
    "arm7": Scenario(
        robot="arm7",
        box=ARM7_BOX,
        q0=ARM7_Q0,
        q1=(0.9,) + ARM7_Q0[1:],
        moving=0,
        joint="vs_joint",
        presets=(1.0, 0.3),
        sampling_aware=True,
        frame_pose=(0.5,) + ARM7_Q0[1:],
        camera=((-0.1, -0.1, 0.75), 1.8, -120.0, -20.0),
    ),
}

CONTROLLERS = ("pd", "state-feedback", "modal")


def scenario(name: str) -> Scenario:
    """The scenario of robot ``name`` (planar_2r, arm7); a :class:`ParameterError` naming
    the valid ones otherwise."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ParameterError(
            f"robot = {name!r} has no contact scenario: valid are " + ", ".join(SCENARIOS),
            "robot",
        ) from None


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
    robot: str = "planar_2r"
    collision: dict[str, Any] | None = None


def model_xml(
    controller: str,
    preset: float,
    joint: Any = None,
    *,
    robot_name: str = "planar_2r",
    timestep: float = 1e-4,
    box: bool = True,
    **options: Any,
) -> str:
    """The scenario's MJCF (its box unless ``box`` is false, reference and design) for
    one case; ``options`` go to :func:`export_mjcf` (e.g. ``dynamics``, ``observer``,
    ``reaction``)."""
    sc = scenario(robot_name)
    return export_mjcf(
        robot(sc.robot, joints=sc.joint if joint is None else joint),
        controller=controller,
        preset=preset,
        reference="step",
        q0=list(sc.q0),
        q1=list(sc.q1),
        t0=sc.t0,
        move_duration=sc.move_duration,
        timestep=timestep,
        obstacles=[sc.box] if box else [],
        sampling_aware=sc.sampling_aware and controller in SCHEDULED_ROBOT_CONTROLLERS,
        **options,
    )


def run_case(
    controller: str,
    preset: float,
    joint: Any = None,
    *,
    robot_name: str = "planar_2r",
    duration: float = 2.0,
    timestep: float = 1e-4,
    record: bool = False,
    observer: Observer | None = None,
    reaction: str = "none",
    box: bool = True,
    **options: Any,
) -> tuple[ContactCase, dict[str, np.ndarray]]:
    """Runs one case in MuJoCo with the plugin (loaded by the caller); returns its figures
    and, with ``record``, the time series every 1 ms (t, contact force, energy, link
    errors, q, the motor command tau_theta; with an observer also r, r_filtered and
    MuJoCo's external joint torque tau_ext) and tau_ext_fine at every physics step.
    joint: one for all joints or one per joint (default: the scenario's).

    observer: a :class:`varistiff.Observer` run by the plugin at the control rate on
    what a robot measures (link q and dq, the spring torque from the measured deflection
    through the element, the robot model's M(q), C and g(q); never MuJoCo's contact
    forces), with ``reaction`` (none, stiffness, float, retract) from the control step
    after a detection. A threshold ``"auto"`` is calibrated first: the same case without the
    box, the core's rule on its residual (:func:`calibrate`). The case's ``collision``
    then holds the detection against MuJoCo's first contact (:func:`collision_summary`).
    box: false runs the scenario without its box (a collision-free run)."""
    require_deflection(observer, "the MuJoCo plugin")
    sc = scenario(robot_name)
    joint = sc.joint if joint is None else joint
    same = dict(robot_name=robot_name, duration=duration, timestep=timestep, **options)
    threshold_rule = "given"
    if observer is not None and observer.core_threshold() is None:
        threshold_rule = "auto"
        auto = calibrate(controller, preset, joint, observer=observer, **same)
        observer = Observer(gain=observer.gain, threshold=tuple(auto), band=observer.band)
    run = _simulate(
        controller, preset, joint, observer=observer, reaction=reaction, box=box, **same
    )
    fine, energy, err, t = run["force_fine"], run["energy"], run["error"], run["t"]
    touching = np.nonzero(fine > 0)[0]
    first = float((touching[0] + 1) * timestep) if touching.size else float("nan")
    impulse = 0.0
    if touching.size:
        window = fine[touching[0] : touching[0] + round(0.3 / timestep)]
        impulse = float(window.sum() * timestep)
    pushing = float(fine[-round(0.5 / timestep) :].mean())
    energy = energy - energy[0]  # from the start, at rest (J)
    after = float(np.interp(first + 0.1, t, energy)) if touching.size else float("nan")
    collision = None
    if observer is not None:
        collision = collision_summary(run, observer, reaction, first, timestep)
        collision["threshold_rule"] = threshold_rule
    case = ContactCase(
        controller=controller,
        preset=float(preset),
        joint=joint if isinstance(joint, str) else ",".join(joint),
        peak_force=float(fine.max()),
        impulse=impulse,
        pushing_force=pushing,
        first_contact=first,
        energy_after=after,
        energy_end=float(energy[-1]),
        max_link_error=float(np.max(np.abs(err))),
        robot=sc.robot,
        collision=collision,
    )
    keep = ("t", "force", "error", "q", "tau_theta", "r", "r_filtered", "tau_ext")
    keep += ("tau_ext_fine",)
    series = {k: run[k] for k in keep if k in run} if record else {}
    if record:
        series["energy"] = energy
    return case, series


def calibrate(
    controller: str,
    preset: float,
    joint: Any = None,
    *,
    observer: Observer,
    robot_name: str = "planar_2r",
    duration: float = 2.0,
    timestep: float = 1e-4,
    **options: Any,
) -> list[float]:
    """The automatic thresholds (N m, one per joint) of ``observer`` for one case: the
    case without its box (collision-free, no reaction) with the plugin's observer at
    these settings, and the core's rule max(6 rms, 1.5 peak, 0.05 N m) of its
    (band-passed) residual, as the plugin reports it at the end (docs/safety.md)."""
    require_deflection(observer, "the MuJoCo plugin")
    free = Observer(gain=observer.gain, threshold=math.inf, band=observer.band)
    run = _simulate(
        controller,
        preset,
        joint,
        robot_name=robot_name,
        duration=duration,
        timestep=timestep,
        observer=free,
        box=False,
        **options,
    )
    return [float(v) for v in run["threshold_auto"]]


def collision_summary(
    run: dict[str, Any], observer: Observer, reaction: str, first_contact: float, timestep: float
) -> dict[str, Any]:
    """The observer's detection against MuJoCo's first contact (``first_contact``, s: the
    first physics step with a normal force on the box, the ground truth), as
    ``varistiff simulate --observer`` reports it: detected, t_detect (s), contact_start,
    delay (s after the first contact), joint (from 1), sign, gain (1/s per joint),
    threshold (N m per joint), band, reaction, peak_ratio (the largest |r_filtered_i| /
    threshold_i) and the residual against MuJoCo's external joint torque (J' f of the
    contacts, ``qfrc_constraint``): tau_ext_peak (N m per joint, every physics step) and
    residual_error, max |r - lag(tau_ext)| (N m per joint), with lag the first-order lag
    1/(1 + s/K_O) the residual follows on an exact model, applied exactly to the
    physics-step torque held over each step."""
    det = run["detection"]
    n = run["r"].shape[1]
    threshold = np.broadcast_to(np.asarray(observer.core_threshold(n), float), (n,))
    lagged = lag(run["tau_ext_fine"], observer.gain, timestep, run["n_sub"])
    contact = None if math.isnan(first_contact) else first_contact
    t_detect = det["t_detect"]
    return {
        "detected": det["detected"],
        "t_detect": t_detect,
        "contact_start": contact,
        "delay": None if t_detect is None or contact is None else t_detect - contact,
        "joint": None if det["joint"] is None else det["joint"] + 1,
        "sign": det["sign"],
        "gain": [float(observer.gain)] * n,
        "threshold": [float(v) for v in threshold],
        "band": None if observer.band is None else list(observer.band),
        "reaction": reaction,
        "peak_ratio": float(np.max(np.abs(run["r_filtered"]) / threshold)),
        "tau_ext_peak": [float(v) for v in np.abs(run["tau_ext_fine"]).max(axis=0)],
        "residual_error": [float(v) for v in np.abs(run["r"] - lagged).max(axis=0)],
    }


def lag(tau_fine: np.ndarray, gain: float, timestep: float, n_sub: int) -> np.ndarray:
    """The first-order lag 1/(1 + s/gain) of the torque ``tau_fine`` (row i: at the end
    of physics step i, held over the next step; zero over the first), exact for that
    piecewise-constant input, sampled at every ``n_sub``-th step from t = 0 (the control
    instants)."""
    a = -math.expm1(-gain * timestep)
    y = np.zeros(tau_fine.shape[1])
    out = [y.copy()]
    held = np.zeros_like(y)
    for i, f in enumerate(tau_fine):
        y = y + a * (held - y)
        held = f
        if (i + 1) % n_sub == 0:
            out.append(y.copy())
    return np.array(out[: len(tau_fine) // n_sub + 1])


def _simulate(
    controller: str,
    preset: float,
    joint: Any,
    *,
    robot_name: str,
    duration: float,
    timestep: float,
    observer: Observer | None = None,
    reaction: str = "none",
    box: bool = True,
    **options: Any,
) -> dict[str, Any]:
    """One run's raw series (module docstring), every 1 ms and every physics step."""
    import mujoco

    sc = scenario(robot_name)
    arm = robot(sc.robot, joints=joint)
    if reaction not in PLUGIN_REACTIONS:
        raise ParameterError(
            f"reaction = {reaction!r}: valid in MuJoCo are " + ", ".join(PLUGIN_REACTIONS),
            "reaction",
        )
    xml = model_xml(
        controller,
        preset,
        joint,
        robot_name=robot_name,
        timestep=timestep,
        box=box,
        **({} if observer is None else {"observer": observer, "reaction": reaction}),
        **options,
    )
    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    d = mujoco.MjData(m)
    start_at(m, d, sc.q0, arm)
    box_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "obstacle0")
    dofs = [int(m.jnt_dofadr[m.actuator_trnid[a, 0]]) for a in range(arm.n)]
    adr = int(m.plugin_stateadr[0])
    n_sub = round(1e-3 / timestep)
    steps = round(duration / 1e-3)
    t = np.arange(steps + 1) * 1e-3
    force = np.zeros(steps + 1)
    energy = np.zeros(steps + 1)
    err = np.zeros((steps + 1, arm.n))
    r = np.zeros((steps + 1, arm.n))
    rf = np.zeros((steps + 1, arm.n))
    tau_ext = np.zeros((steps + 1, arm.n))
    tau_theta = np.zeros((steps + 1, arm.n))
    qs = np.zeros((steps + 1, arm.n))
    qadr = [int(m.jnt_qposadr[m.actuator_trnid[a, 0]]) for a in range(arm.n)]
    f6 = np.zeros(6)
    # the step reference, to measure the link error against
    q_start, q_goal = np.array(sc.q0), np.array(sc.q1)
    q_d = np.array([smooth_step(tk, q_start, q_goal, sc.t0, sc.move_duration)[0] for tk in t])
    j_theta = [jt.J_theta for jt in arm.joints]
    fine = np.zeros(steps * n_sub)  # the force at every physics step
    tau_fine = np.zeros((steps * n_sub, arm.n))  # MuJoCo's J' f at every physics step
    obs: dict[str, Any] = {}
    for k in range(steps + 1):
        mujoco.mj_forward(m, d)  # at a control instant: the controller and observer run
        force[k] = _box_force(mujoco, m, d, box_id, f6)
        e = d.energy[0] + d.energy[1] + float(spring_potential(m, d).sum())
        for i in range(arm.n):
            e += 0.5 * j_theta[i] * d.act[2 * i + 1] ** 2
        energy[k] = e
        qs[k] = d.qpos[qadr]
        err[k] = qs[k] - q_d[k]
        tau_ext[k] = d.qfrc_constraint[dofs]
        tau_theta[k] = d.plugin_state[adr + 3 : adr + 3 + arm.n]
        if observer is not None:
            obs = observer_state(m, d)
            r[k], rf[k] = obs["r"], obs["r_filtered"]
        if k == steps:
            break
        for j in range(n_sub):
            mujoco.mj_step(m, d)
            # every physics step: the impulse, and a peak the 1 ms log would miss
            mujoco.mj_forward(m, d)
            fine[k * n_sub + j] = _box_force(mujoco, m, d, box_id, f6)
            tau_fine[k * n_sub + j] = d.qfrc_constraint[dofs]
    out: dict[str, Any] = {
        "t": t,
        "force": force,
        "force_fine": fine,
        "energy": energy,
        "error": err,
        "q": qs,
        "tau_theta": tau_theta,
        "n_sub": n_sub,
    }
    if observer is not None:
        out.update(
            r=r,
            r_filtered=rf,
            tau_ext=tau_ext,
            tau_ext_fine=tau_fine,
            threshold_auto=obs["threshold_auto"],
            detection={k: obs[k] for k in ("detected", "t_detect", "joint", "sign")},
        )
    return out


def _box_force(mujoco, m, d, box: int, f6: np.ndarray) -> float:
    f = 0.0
    for c in range(d.ncon):
        con = d.contact[c]
        if box in (con.geom1, con.geom2):
            mujoco.mj_contactForce(m, d, c, f6)
            f += f6[0]
    return f


def default_cases(
    robot_name: str = "planar_2r", presets: Sequence[float] | None = None
) -> list[tuple[str, float]]:
    """Every controller at each preset (default: the scenario's stiffest, then its
    softest)."""
    presets = scenario(robot_name).presets if presets is None else presets
    return [(c, float(p)) for p in presets for c in CONTROLLERS]


def run(
    cases: Sequence[tuple[str, float]] | None = None,
    joint: Any = None,
    out: str | Path | None = None,
    duration: float = 2.0,
    robot_name: str = "planar_2r",
    observer: Observer | None = None,
    reaction: str = "none",
) -> dict[str, Any]:
    """All cases (default: :func:`default_cases`) with ``joint`` (default: the
    scenario's); with ``out``, writes contact.json, contact.png and frame.png (or a note
    why no frame was rendered, also in contact.json's "frame") there. With ``observer``
    (and ``reaction``) every case runs the plugin's collision observer
    (:func:`run_case`) and gains ``collision``."""
    sc = scenario(robot_name)
    joint = sc.joint if joint is None else joint
    load()
    cases = default_cases(robot_name) if cases is None else list(cases)
    results, series = [], {}
    for controller, preset in cases:
        case, s = run_case(
            controller,
            preset,
            joint,
            robot_name=robot_name,
            duration=duration,
            record=out is not None,
            observer=observer,
            reaction=reaction,
        )
        results.append(asdict(case))
        series[(controller, preset)] = s
    report: dict[str, Any] = {
        "robot": sc.robot,
        "joint": joint,
        "duration": duration,
        "box": asdict(sc.box),
        "q0": sc.q0,
        "q1": sc.q1,
        "t0": sc.t0,
        "move_duration": sc.move_duration,
        "observer": None if observer is None else asdict(observer),
        "reaction": reaction if observer is not None else None,
        "cases": results,
    }
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        _plot(series, out / "contact.png", sc)
        report["frame"] = render_frame(joint, out / "frame.png", robot_name)
        (out / "contact.json").write_text(dumps(report) + "\n")
    return report


def _plot(series: dict, path: Path, sc: Scenario) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    observed = any("r" in s for s in series.values())
    fig, axes = plt.subplots(
        3 if observed else 2, 1, sharex=True, figsize=(7, 7 if observed else 5)
    )
    a, b = axes[0], axes[1]
    for (controller, preset), s in series.items():
        label = f"{controller}, preset {preset:g}"
        line = a.plot(s["t"], s["force"], label=label)[0]
        b.plot(s["t"], s["error"][:, sc.moving], label=label)
        if observed and "r" in s:
            c = axes[2]
            c.plot(s["t"], s["r"][:, sc.moving], color=line.get_color())
            c.plot(s["t"], s["tau_ext"][:, sc.moving], ":", color=line.get_color())
    a.set_ylabel("contact force (N)")
    b.set_ylabel(f"joint {sc.moving + 1} error q - q_d (rad)")
    if observed:
        axes[2].set_ylabel(f"joint {sc.moving + 1}: r (solid), tau_ext (dotted) (N m)")
    axes[-1].set_xlabel("t (s)")
    a.set_title(f"{sc.robot} through a box")
    a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def render_frame(joint: Any, path: str | Path, robot_name: str = "planar_2r") -> str:
    """Renders the arm against the box offscreen (``mujoco.Renderer``) into ``path``;
    returns the file written, or a line saying why not (no GL context). It renders in a
    child process, because a GL library that cannot make a context may abort the process
    that tries; the child uses the caller's ``MUJOCO_GL``, else ``egl`` (Debian's
    libegl1 with Mesa's drivers; ``osmesa`` needs libosmesa6)."""
    import subprocess
    import sys

    env = dict(os.environ)
    env.setdefault("MUJOCO_GL", "egl")
    package_root = str(Path(__file__).resolve().parents[2])  # the dir holding varistiff/
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [package_root, env.get("PYTHONPATH")]))
    code = (
        "import json, sys; from varistiff.mujoco.contact import _render; "
        "print(_render(json.loads(sys.argv[1]), sys.argv[2], sys.argv[3]))"
    )
    argv = [sys.executable, "-c", code, json.dumps(joint), str(path), robot_name]
    try:
        done = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"not rendered: {type(exc).__name__}: {exc}"
    if done.returncode != 0:
        lines = [ln for ln in (done.stderr or "").splitlines() if ln.strip()]
        last = lines[-1] if lines else "no message"
        return (
            f"not rendered: the renderer's process (MUJOCO_GL={env['MUJOCO_GL']}) exited "
            f"with status {done.returncode}: {last}"
        )
    return done.stdout.strip().splitlines()[-1] if done.stdout.strip() else "not rendered"


def _render(joint: Any, path: str, robot_name: str) -> str:
    """:func:`render_frame`'s work, in the process that calls it."""
    sc = scenario(robot_name)
    try:
        import mujoco

        load()
        xml = export_mjcf(sc.robot, joints=joint, obstacles=[sc.box], floor=False)
        m = mujoco.MjModel.from_xml_string(xml)
        d = mujoco.MjData(m)
        d.qpos[:] = sc.frame_pose  # the arm at the box
        mujoco.mj_forward(m, d)
        with mujoco.Renderer(m, 480, 640) as r:
            cam = mujoco.MjvCamera()
            lookat, cam.distance, cam.azimuth, cam.elevation = sc.camera
            cam.lookat[:] = lookat
            r.update_scene(d, camera=cam)
            pixels = r.render()
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        plt.imsave(path, pixels)
        return str(path)
    except Exception as exc:  # no GL context (EGL/OSMesa) on this machine
        msg = " ".join(str(exc).split())
        gl = os.environ.get("MUJOCO_GL", "")
        return f"not rendered (MUJOCO_GL={gl}): {type(exc).__name__}: {msg}"
