"""The MuJoCo actuator plugin varistiff.vsa (crates/varistiff-mujoco, docs/mujoco.md).

MuJoCo integrates the links (RK4) and, through the plugin's actuator state, the motors;
`varistiff simulate` integrates the same reduced model (RK4, same step, same control
instants). Without contacts the two must agree on the link angles to rounding (< 1e-9
rad: the ODE is the same, only the link dynamics' arithmetic differs), and
MuJoCo's run must conserve energy with the controller off.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import varistiff as vs
from varistiff.sim.robot import robot, simulate_robot

mujoco = pytest.importorskip("mujoco")

ROOT = Path(__file__).resolve().parents[1]
DT = 1e-4  # MuJoCo's RK4 step, = varistiff simulate's physics step (10 kHz)
CONTROL_DT = 1e-3
DURATION = 3.0


@pytest.fixture(autouse=True)
def _own_directory(tmp_path, monkeypatch):
    """MuJoCo writes run-time warnings to MUJOCO_LOG.TXT in the working directory: keep it
    out of the checkout (and apart between xdist workers)."""
    monkeypatch.chdir(tmp_path)


@pytest.fixture(scope="session")
def plugin():
    """The plugin: built from this checkout when varistiff is installed from it (editable;
    cargo is incremental), else the installed one (a wheel ships it)."""
    import shutil

    import varistiff.mujoco as vmj

    script = ROOT / "scripts" / "build_mujoco_plugin.sh"
    from_checkout = Path(vs.__file__).resolve().is_relative_to(ROOT / "python")
    if from_checkout and script.is_file() and shutil.which("cargo"):
        env = {**os.environ, "PYTHON": sys.executable}
        subprocess.run([str(script)], check=True, env=env)
    return vmj.load()


def _run_mujoco(xml: str, q0, duration=DURATION, energy=False):
    m = mujoco.MjModel.from_xml_string(xml)
    # without contacts: varistiff's arms have none (arm7's links fold into each other)
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    if energy:
        m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    d = mujoco.MjData(m)
    d.qpos[:] = q0
    n_sub = round(CONTROL_DT / m.opt.timestep)
    steps = round(duration / CONTROL_DT)
    q = np.empty((steps + 1, m.nv))
    act = np.empty((steps + 1, m.na))
    e = np.empty((steps + 1, 2))
    mujoco.mj_forward(m, d)
    for k in range(steps + 1):
        q[k] = d.qpos
        act[k] = d.act
        e[k] = d.energy
        if k == steps:
            break
        mujoco.mj_step(m, d, nstep=n_sub)
    return m, q, act, e


def _model(name, joint, controller, *, q1=None, preset=1.0, reference="step"):
    return vs.mujoco.export_mjcf(
        name,
        joints=joint,
        controller=controller,
        preset=preset,
        reference=reference,
        q1=q1,
        timestep=DT,
        control_rate=1.0 / CONTROL_DT,
    )


def _ours(name, joint, controller, q0, q1, preset=1.0, sampling_aware=False):
    arm = robot(name, joints=joint)
    res = simulate_robot(
        arm,
        controller,
        preset=preset,
        reference="hold" if q1 is None else "step",
        q0=q0,
        q1=q1,
        t0=0.5,  # the CLI's step (and the plugin's default)
        move_duration=0.5,
        duration=DURATION,
        model="reduced",
        control_rate=1.0 / CONTROL_DT,
        physics_rate=1.0 / DT,
        sampling_aware=sampling_aware,
    )
    assert res.completed, res.error
    return arm, res


def _one_link_urdf(tmp_path: Path) -> Path:
    text = (ROOT / "python/varistiff/data/robots/planar_2r.urdf").read_text()
    start, end = text.index('  <link name="link2">'), text.index('  <link name="tip"/>')
    text = text[:start] + text[end:]
    start, end = text.index('  <joint name="joint2"'), text.index('  <joint name="tip_fixed"')
    text = text[:start] + text[end:]
    text = text.replace('<parent link="link2"/>', '<parent link="link1"/>')
    path = tmp_path / "one_link.urdf"
    path.write_text(text)
    return path


def test_plugin_path_load_and_cli(plugin, capsys):
    from varistiff.cli import main

    assert plugin == vs.mujoco.plugin_path() and plugin.is_file()
    assert vs.mujoco.load() == plugin  # once per process, idempotent
    assert main(["mujoco", "plugin-path"]) == 0
    assert capsys.readouterr().out.strip() == str(plugin)


def test_one_link_pd_agrees_with_varistiff_simulate(plugin, tmp_path):
    urdf = _one_link_urdf(tmp_path)
    xml = _model(str(urdf), "vs_joint", "pd", q1=0.5)
    _, q_mj, _, _ = _run_mujoco(xml, [0.0])
    _, res = _ours(str(urdf), "vs_joint", "pd", [0.0], [0.5])
    err = np.max(np.abs(q_mj[:, 0] - res["q_1"]))
    assert np.max(np.abs(res["q_1"])) > 0.4  # it moved
    assert err < 1e-9, err  # the same ODE: measured 3e-15 rad


CONTROLLERS = ("none", "pd", "state-feedback", "modal")
CASES = [
    (name, joint, controller)
    for name in ("planar_2r", "arm7")
    for joint in ("vs_joint", "qa_joint")
    for controller in CONTROLLERS
]
MOVES = {  # (q0, q1): released from q0 with the controller off, else a step 0 -> q1
    "planar_2r": ([0.4, -0.3], [0.4, -0.3]),
    "arm7": ([0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05], [0.2, -0.2] * 3 + [0.2]),
}


@pytest.mark.parametrize(("name", "joint", "controller"), CASES)
def test_links_agree_with_varistiff_simulate(plugin, name, joint, controller):
    """3 s in MuJoCo (RK4, 1e-4 s) against `varistiff simulate` (reduced model, RK4 at
    10 kHz, control at 1 kHz), the same design on both sides: measured agreement 3e-15 to
    5e-13 rad on the links and motors (the same ODE; only MuJoCo's link arithmetic differs).
    arm7's scheduled designs are sampling-aware (the continuous design's sampled loop is
    unstable at its stiff wrists, docs/control.md Sec. 8: it would amplify rounding)."""
    start, target = MOVES[name]
    n = len(start)
    q0, q1 = (start, None) if controller == "none" else ([0.0] * n, target)
    sampled = name == "arm7" and controller in ("state-feedback", "modal")
    xml = vs.mujoco.export_mjcf(
        name,
        joints=joint,
        controller=controller,
        reference="hold" if q1 is None else "step",
        q1=q1,
        timestep=DT,
        control_rate=1.0 / CONTROL_DT,
        sampling_aware=sampled,
    )
    _, q_mj, act, _ = _run_mujoco(xml, q0)
    _, res = _ours(name, joint, controller, q0, q1, sampling_aware=sampled)
    moved = max(np.ptp(res[f"q_{i + 1}"]) for i in range(n))
    assert moved > 0.1  # the arm moved
    for i in range(n):
        err = np.max(np.abs(q_mj[:, i] - res[f"q_{i + 1}"]))
        assert err < 1e-9, (i, err)
        # the motor side too: theta = q + phi (act[2 i])
        err_theta = np.max(np.abs(q_mj[:, i] + act[:, 2 * i] - res[f"theta_{i + 1}"]))
        assert err_theta < 1e-9, (i, err_theta)


def _step_move(xml: str, sampling_aware: bool | None, timestep: float, duration: float):
    """planar_2r (vs_joint) under the state feedback, 0 -> (0.4, -0.3) from 0.5 s lasting
    0.5 s, in MuJoCo (``xml``) and in `simulate_robot` (``sampling_aware`` None: its
    default): the largest link-angle difference (rad)."""
    _, q_mj, _, _ = _run_mujoco(xml, [0.0, 0.0], duration=duration)
    kw = {} if sampling_aware is None else {"sampling_aware": sampling_aware}
    res = simulate_robot(
        robot("planar_2r", joints="vs_joint"), "state-feedback", reference="step",
        q0=[0.0, 0.0], q1=[0.4, -0.3], t0=0.5, move_duration=0.5, duration=duration,
        model="reduced", control_rate=1.0 / CONTROL_DT, physics_rate=1.0 / timestep, **kw,
    )  # fmt: skip
    assert res.completed, res.error
    assert np.ptp(res["q_1"]) > 0.39  # it moved
    return max(np.max(np.abs(q_mj[:, i] - res[f"q_{i + 1}"])) for i in range(2))


@pytest.mark.filterwarnings("ignore::varistiff.sim.sampled_loop.PoorlyDampedWarning")
def test_the_export_and_simulate_robot_default_to_the_same_design(plugin):
    """The gap of 7e-6 to 8e-6 rad once measured between this move in the plugin and in
    `simulate_robot` at any timestep (docs/mujoco.md, "Agreement") was a set-up
    difference: the export's and the plugin's default design of (12) was the continuous
    one, `simulate_robot`'s the core's sampling-aware one (the robots' default). The
    defaults are now the core's on every side: the export's default, an MJCF without the
    attribute and `simulate_robot`'s default run the same loop (measured 1e-13 to 3e-13
    rad at a 1 ms step); the continuous design stays 7.2e-6 rad from the sampling-aware
    one whatever the step (1 ms and 0.1 ms), and agrees with the continuous
    `simulate_robot` to rounding: the designs differ, not the model."""
    from varistiff.model.config import defaults

    dt, duration = 1e-3, 1.2  # the largest gap is at 0.94 s, in the move
    common = dict(joints="vs_joint", controller="state-feedback", reference="step",
                  q1=[0.4, -0.3], t0=0.5, move_duration=0.5, control_rate=1.0 / CONTROL_DT)
    xml = vs.mujoco.export_mjcf("planar_2r", timestep=dt, **common)
    aware = defaults("robot")["sampling_aware"]
    line = f'<config key="sampling_aware" value="{str(aware).lower()}" />'
    assert line in xml  # the export writes the core's default
    assert _step_move(xml, None, dt, duration) < 1e-9
    # the plugin's own default when the attribute is absent is the core's too
    bare = _run_mujoco(xml.replace(line, ""), [0.0, 0.0], duration=duration)[1]
    np.testing.assert_array_equal(bare, _run_mujoco(xml, [0.0, 0.0], duration=duration)[1])
    # the other design: the former gap against simulate_robot's default, at either step
    for step in (dt, DT):
        other = vs.mujoco.export_mjcf("planar_2r", timestep=step, sampling_aware=not aware,
                                      **common)  # fmt: skip
        gap = _step_move(other, None, step, duration)
        assert 1e-6 < gap < 1e-4, (step, gap)
    assert _step_move(other, not aware, DT, duration) < 1e-9


@pytest.mark.parametrize("joint", ["vs_joint", "qa_joint"])
def test_energy_is_conserved_with_the_controller_off(plugin, joint):
    xml = _model("planar_2r", joint, "none", reference="hold")
    m, q, act, e = _run_mujoco(xml, [0.6, -0.5], energy=True)
    arm = robot("planar_2r", joints=joint)
    sigma = arm.sigma_from_fraction(1.0)
    total = e[:, 0] + e[:, 1]
    for i, jt in enumerate(arm.joints):
        phi, dtheta = act[:, 2 * i], act[:, 2 * i + 1]
        total = total + 0.5 * jt.J_theta * dtheta**2 + jt.element.potential(phi, sigma[i])
    swing = np.ptp(e[:, 1])  # the kinetic energy exchanged
    assert swing > 1.0
    drift = np.max(np.abs(total - total[0]))
    assert drift < 1e-6 * swing, (drift, swing)


BAD = [
    ('<config key="joint" value="no_such_joint"/>', "joint", "no_such_joint"),
    ('<config key="preset" value="1.5"/>', "preset", "1.5"),
    ('<config key="controller" value="pid"/>', "controller", "pid"),
    ('<config key="controller" value="pd"/>', "robot", "missing"),
    ('<config key="control_rate" value="3000"/>', "control_rate", "3000"),
    ('<config key="sigma" value="0.5"/>', "sigma", "0.5"),
    ('<config key="no_such_attribute" value="1"/>', "no_such_attribute", None),
    ('<config key="dynamics" value="pinocchio"/>', "dynamics", "pinocchio"),
    ('<config key="model" value="exact"/>', "model", "exact"),
]


def _one_actuator(config: str, joint: str = "hinge", actdim: int = 2) -> str:
    return f"""
<mujoco>
  <option timestep="1e-4" integrator="RK4"/>
  <extension><plugin plugin="varistiff.vsa"><instance name="vsa">{config}</instance>
  </plugin></extension>
  <worldbody><body><joint name="hinge" axis="0 1 0"/>
    <geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.03" mass="2"/></body></worldbody>
  <actuator><plugin joint="{joint}" plugin="varistiff.vsa" instance="vsa" actdim="{actdim}"/>
  </actuator>
</mujoco>"""


def test_a_good_one_actuator_model_loads_and_swings(plugin):
    m = mujoco.MjModel.from_xml_string(_one_actuator('<config key="joint" value="sea"/>'))
    d = mujoco.MjData(m)
    d.qpos[0] = 0.3
    mujoco.mj_step(m, d, nstep=2000)
    assert abs(d.qpos[0] - 0.3) > 1e-3 and np.isfinite(d.act).all()


@pytest.mark.parametrize(("config", "attribute", "value"), BAD)
def test_bad_attributes_fail_at_load_naming_them(plugin, config, attribute, value):
    with pytest.raises(ValueError) as exc:
        mujoco.MjModel.from_xml_string(_one_actuator(config))
    text = str(exc.value)
    assert attribute in text, text
    if value is not None:
        assert value in text, text


def test_a_missing_joint_or_wrong_actdim_fails_at_load(plugin):
    with pytest.raises(ValueError, match="no_such_hinge"):
        mujoco.MjModel.from_xml_string(_one_actuator("", joint="no_such_hinge"))
    with pytest.raises(ValueError, match="actdim"):
        mujoco.MjModel.from_xml_string(_one_actuator("", actdim=1))


@pytest.mark.parametrize("name", ["planar_2r", "arm7"])
def test_export_keeps_the_urdf_links_exactly(name):
    """MuJoCo's M(q) and gravity of the exported MJCF are varistiff's to rounding (the
    writer's six digits replaced by the full inertia tensors); the capsules add no mass."""
    import re

    from varistiff.model.rigid_body import load_rigid_body

    xml = vs.mujoco.export_mjcf(name)
    xml = re.sub(r"<extension>.*?</extension>|<actuator>.*?</actuator>", "", xml, flags=re.S)
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    rb = load_rigid_body(name)
    for q in (np.zeros(m.nq), np.linspace(0.1, 0.7, m.nq), np.linspace(-1.2, 0.9, m.nq)):
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        mass = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, mass)
        assert np.max(np.abs(mass - np.array(rb.mass_matrix(q)))) < 1e-12
        assert np.max(np.abs(d.qfrc_bias - np.array(rb.gravity(q)))) < 1e-12


@pytest.mark.parametrize("controller", ["state-feedback", "modal"])
def test_contact_soft_preset_lowers_the_impulse_on_the_box(plugin, controller):
    """planar_2r's tip hits a fixed box (varistiff.mujoco.contact, a move the soft spring
    can follow). Under the scheduled controllers the soft preset (0.1; 0 cannot hold the
    arm against gravity) lowers the impulse over the 0.3 s after the impact: measured
    1.74 N s (state feedback) and 1.85 N s (modal) against 5.82 N s at the stiffest
    preset, qa_joint. The impact's peak (82 N) is the link's own: the same at both."""
    from varistiff.mujoco.contact import run_case

    stiff, _ = run_case(controller, 1.0, "qa_joint", duration=1.05)
    soft, _ = run_case(controller, 0.1, "qa_joint", duration=1.05)
    assert 0.6 < stiff.first_contact < 0.75 and 0.6 < soft.first_contact < 0.75  # both hit
    assert soft.impulse < 0.5 * stiff.impulse, (soft.impulse, stiff.impulse)
    assert soft.peak_force < 1.01 * stiff.peak_force, (soft.peak_force, stiff.peak_force)


def test_cli_export_writes_a_loadable_model(plugin, tmp_path, capsys):
    from varistiff.cli import main

    out = tmp_path / "model.xml"
    argv = ["mujoco", "export", "--robot", "planar_2r", "--joints", "qa_joint,vs_joint"]
    argv += ["--controller", "modal", "--preset", "0.5"]
    argv += ["--obstacle", "box:-0.4,0,-0.93:0.1,0.4,0.1"]
    assert main([*argv, "--out", str(out)]) == 0
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nu == 2 and m.na == 4 and m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "obstacle0") >= 0
    box = m.geom_size[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "obstacle0")]
    np.testing.assert_allclose(box, [0.05, 0.2, 0.05])  # edge lengths -> half sizes
    assert '<config key="sampling_aware" value="true" />' in out.read_text()  # the core's
    assert main([*argv, "--no-sampling-aware", "--out", str(out)]) == 0
    assert '<config key="sampling_aware" value="false" />' in out.read_text()
    capsys.readouterr()
    assert main(["mujoco", "export", "--robot", "planar_2r", "--obstacle", "box:1,2", "--out",
                 str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--obstacle" in err


@pytest.mark.parametrize("dynamics", ["robot", "mujoco"])
def test_ctrl_reference_reset_and_copy(plugin, dynamics):
    """reference="ctrl": q_d is data.ctrl (a MuJoCo user's input, its derivatives 0). The
    state feedback (12) brings the links to rest at q_d (a motor PD would leave the link
    ringing: it damps the motor only). mj_resetData restarts the plugin (the same run
    again, bit for bit) and a copied MjData carries on exactly as the original (with
    dynamics="mujoco", on its own scratch data)."""
    xml = vs.mujoco.export_mjcf(
        "planar_2r", joints="qa_joint", controller="state-feedback", timestep=DT,
        dynamics=dynamics,
    )
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    d.ctrl[:] = (0.3, -0.2)
    mujoco.mj_step(m, d, nstep=10000)
    half = mujoco.MjData(m)
    mujoco.mj_copyData(half, m, d)
    mujoco.mj_step(m, d, nstep=20000)
    assert np.max(np.abs(d.qpos - (0.3, -0.2))) < 1e-3 and np.max(np.abs(d.qvel)) < 1e-3
    mujoco.mj_step(m, half, nstep=20000)
    copy_q = half.qpos.copy()
    np.testing.assert_array_equal(copy_q, d.qpos)
    first = d.qpos.copy()
    mujoco.mj_resetData(m, d)
    d.ctrl[:] = (0.3, -0.2)
    mujoco.mj_step(m, d, nstep=30000)
    np.testing.assert_array_equal(d.qpos, first)


def test_arm7_contact_soft_preset_lowers_the_impulse_on_the_box(plugin):
    """arm7 turns its base joint so that its bent wrist hits a box (contact.SCENARIOS):
    under the sampling-aware state feedback the soft preset (0.3, the softest at which
    the decentralised design still holds the upright arm against gravity with vs_joint)
    lowers the impulse over the 0.3 s after the impact: measured 2.98 N s against 7.98 N s
    at the stiffest preset; the first peak (39 N) is the wrist's own inertia stopping."""
    from varistiff.mujoco.contact import run_case

    stiff, _ = run_case("state-feedback", 1.0, robot_name="arm7", duration=1.05)
    soft, _ = run_case("state-feedback", 0.3, robot_name="arm7", duration=1.05)
    assert stiff.robot == "arm7" and stiff.joint == "vs_joint"
    assert 0.7 < stiff.first_contact < 0.75 and 0.7 < soft.first_contact < 0.75  # both hit
    assert soft.impulse < 0.5 * stiff.impulse, (soft.impulse, stiff.impulse)
    assert soft.peak_force < 1.05 * stiff.peak_force, (soft.peak_force, stiff.peak_force)


def test_cli_contact_writes_the_report_plot_and_frame(plugin, tmp_path, capsys):
    """`varistiff mujoco contact`: contact.json (the cases), contact.png and frame.png, or
    the reason no frame was rendered (no GL context), in contact.json and on stdout."""
    import json

    from varistiff.cli import main

    out = tmp_path / "contact"
    argv = ["mujoco", "contact", "--robot", "planar_2r", "--presets", "1", "--duration", "1.05"]
    assert main([*argv, "--out", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    saved = json.loads((out / "contact.json").read_text())
    assert report["cases"] == saved["cases"]
    assert [c["controller"] for c in report["cases"]] == ["pd", "state-feedback", "modal"]
    assert report["robot"] == "planar_2r" and report["joint"] == "qa_joint"
    assert all(c["peak_force"] > 10.0 for c in report["cases"])  # every case hit the box
    assert (out / "contact.png").stat().st_size > 1000
    frame = report["frame"]
    assert frame == str(out / "frame.png") or frame.startswith("not rendered"), frame
    if not frame.startswith("not rendered"):
        assert (out / "frame.png").stat().st_size > 1000


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["--robot", "arm8"], "robot"),
        (["--duration", "0.5"], "--duration"),
        (["--duration", "x"], "--duration"),
        (["--joints", "no_such_joint"], "no_such_joint"),
        (["--joints", "qa_joint,qa_joint,qa_joint"], "joints"),
        (["--presets", "1,1.5"], "--presets"),
    ],
)
def test_cli_contact_bad_input_exits_2_with_one_line(argv, option, capsys):
    from varistiff.cli import main

    assert main(["mujoco", "contact", *argv]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and option in err, err


def _steps(xml: str, duration: float, payload: bool = False) -> np.ndarray:
    """The link angles every 1 ms of a run without contacts (``payload``: 0.5 kg at
    planar_2r's tip, in the MJCF only)."""
    if payload:
        tip = '<frame pos="0 0 -0.5" />'
        assert tip in xml
        xml = xml.replace(
            tip,
            tip + '<body name="payload" pos="0 0 -0.5"><inertial pos="0 0 0" mass="0.5" '
            'diaginertia="1e-4 1e-4 1e-4" /></body>',
        )
    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    d = mujoco.MjData(m)
    q = []
    for _ in range(round(duration / CONTROL_DT)):
        mujoco.mj_step(m, d, nstep=round(CONTROL_DT / DT))
        q.append(d.qpos.copy())
    return np.array(q)


@pytest.mark.parametrize(
    ("name", "controller"),
    [
        ("planar_2r", "pd"),
        ("planar_2r", "state-feedback"),
        ("planar_2r", "modal"),
        ("arm7", "state-feedback"),
        ("arm7", "modal"),
    ],
)
def test_dynamics_mujoco_runs_as_the_urdf_model_on_the_export(plugin, name, controller):
    """dynamics="mujoco": the controllers take M(q) (mj_fullM), g(q_d), dg/dq(q_d) and
    tau_d along the reference (mj_rne on a scratch mjData) from MuJoCo. The export's links
    are the URDF's (to 1e-15), so the run is the URDF model's: measured 5e-16 (pd) to
    8e-12 rad (arm7 modal; dg/dq by fourth-order differences)."""
    start, target = MOVES[name]
    runs = {}
    for dynamics in ("robot", "mujoco"):
        xml = vs.mujoco.export_mjcf(
            name,
            joints="qa_joint",
            controller=controller,
            reference="step",
            q1=target,
            timestep=DT,
            sampling_aware=name == "arm7",
            dynamics=dynamics,
        )
        runs[dynamics] = _steps(xml, 1.5)
    assert np.ptp(runs["robot"]) > 0.3  # it moved
    err = np.max(np.abs(runs["robot"] - runs["mujoco"]))
    assert err < 1e-9, err


@pytest.mark.parametrize("controller", ["state-feedback", "modal"])
def test_dynamics_mujoco_holds_a_payload_the_urdf_lacks(plugin, controller):
    """A 0.5 kg payload at planar_2r's tip in the MJCF only: on the URDF's dynamics the
    state feedback compensates the wrong gravity and rests 0.016 rad off q_d (no integral
    action); on MuJoCo's (dynamics="mujoco") it rests at q_d (measured 1e-7 rad)."""
    q1 = [0.4, -0.3]
    err = {}
    for dynamics in ("robot", "mujoco"):
        xml = vs.mujoco.export_mjcf(
            "planar_2r",
            joints="qa_joint",
            controller=controller,
            reference="step",
            q1=q1,
            timestep=DT,
            dynamics=dynamics,
        )
        q = _steps(xml, 3.0, payload=True)
        err[dynamics] = np.max(np.abs(q[-1] - q1))
    assert err["robot"] > 5e-3, err
    assert err["mujoco"] < 1e-5, err


def _renamed_joint_file(tmp_path: Path, name: str, extra: str = "") -> Path:
    """A joint file with the built-in ``name``'s parameters under another name (so that
    the exporter resolves it into numbers), plus ``extra`` TOML."""
    from varistiff.model.joints import joint

    path = tmp_path / f"mine_{name}.toml"
    text = joint(name).to_toml().replace(f'name = "{name}"', 'name = "mine"')
    path.write_text(text + extra)
    return path


@pytest.mark.parametrize("name", ["vs_joint", "qa_joint"])
def test_a_joint_file_equal_to_a_builtin_gives_the_same_run(plugin, tmp_path, name):
    """The plugin reads no files: the exporter resolves a joint file into the attributes
    element_spec (its [element] table as TOML), inertias, tau_theta_max, from which the
    plugin builds the same joint as the built-in: the same run, bit for bit. A file that is
    a built-in unchanged exports as its name."""
    from varistiff.model.joints import joint

    path = _renamed_joint_file(tmp_path, name)
    config = vs.mujoco.joint_config([str(path), str(path)])
    assert set(config) == {"element_spec", "inertias", "tau_theta_max"}
    same = tmp_path / f"{name}.toml"
    joint(name).save(same)
    assert vs.mujoco.joint_config([str(same)]) == {"joint": name}
    runs = []
    for joints in (name, str(path)):
        xml = vs.mujoco.export_mjcf(
            "planar_2r", joints=joints, controller="state-feedback", reference="step",
            q1=[0.3, -0.2], timestep=DT,
        )
        assert ('key="element_spec"' in xml) == (joints != name)
        runs.append(_steps(xml, 1.5))
    assert np.ptp(runs[0]) > 0.2
    np.testing.assert_array_equal(runs[0], runs[1])


def test_joint_config_refuses_what_the_plugin_cannot_model(tmp_path):
    import varistiff.mujoco  # noqa: F401 (vs.mujoco, without the plugin fixture)
    from varistiff.errors import ParameterError

    lossy = _renamed_joint_file(tmp_path, "qa_joint", "\n[dissipation]\ntau_f_phi = 0.05\n")
    with pytest.raises(ParameterError, match="dissipation"):
        vs.mujoco.joint_config([str(lossy)])


def test_polynomial_and_spline_cams_agree_with_varistiff_simulate(plugin):
    """Any element of the core reaches the plugin as its spec (element_spec): planar_2r
    with a polynomial cam on joint 1 and a spline cam on joint 2 (the lift of vs_joint's
    circular groove, sampled) swings in MuJoCo as in `simulate_robot` (reduced model, the
    same RK4 steps): to rounding, as the built-in joints (< 1e-9 rad; measured ~1e-13)."""
    from varistiff.model.elements import ElasticElement
    from varistiff.model.joints import Joint

    base = vs.joint("vs_joint")
    lo, hi = base.element.sigma_range
    phi = np.linspace(0.0, 0.25, 26)
    p = base.element.params()
    rho, radius, k, pm = p["rho"], p["radius"], p["k"], base.element.phi_max
    lift = rho - np.sqrt(rho**2 - (radius * phi) ** 2)  # a circular groove's lift, sampled
    poly = ElasticElement.cam_roller_polynomial(k, (0.5 * radius**2 / rho, 0.0, 0.0, 0.0),
                                                lo, hi, pm)  # fmt: skip
    spline = ElasticElement.cam_roller_spline(k, phi, lift, lo, hi, pm)
    i = base.inertias
    joints = [Joint(e, i["J_theta"], i["J_q"], i["J_c"], i["J_r"], i["J_sigma"],
                    i["gear_ratio"], name=n) for e, n in ((poly, "poly"), (spline, "spline"))]
    arm = robot("planar_2r", joints=joints)
    xml = vs.mujoco.export_mjcf(arm, controller="none", reference="hold", timestep=DT,
                                control_rate=1.0 / CONTROL_DT, preset=0.5)  # fmt: skip
    assert 'key="element_spec"' in xml and "spline" in xml and "polynomial" in xml
    start = [0.4, -0.3]
    _, q_mj, act, _ = _run_mujoco(xml, start, duration=1.0)
    res = simulate_robot(arm, "none", preset=0.5, reference="hold", q0=start, duration=1.0,
                         model="reduced", control_rate=1.0 / CONTROL_DT, physics_rate=1.0 / DT)
    assert res.completed, res.error
    assert max(np.ptp(res[f"phi_{j}"]) for j in (1, 2)) > 1e-3  # the springs work
    for j in range(2):
        err = np.max(np.abs(q_mj[:, j] - res[f"q_{j + 1}"]))
        assert err < 1e-9, (j, err)


SPEC = "kind = &quot;linear&quot;&#10;k = 300.0&#10;phi_max = 0.3"  # sea's element
PARAMS = (
    f'<config key="element_spec" value="{SPEC}"/>'
    '<config key="inertias" value="0.5 0.5 0 0 0 100"/>'
)
BAD_JOINTS = [
    ('<config key="joint" value="my_joint.toml"/>', "joint", "varistiff mujoco export"),
    ('<config key="joint" value="sea"/>' + PARAMS, "exclude", "element_spec"),
    ('<config key="element_spec" value="kind = &quot;spring&quot;"/>'
     '<config key="inertias" value="0.5 0.5 0 0 0 100"/>', "element_spec", "spring"),
    (f'<config key="element_spec" value="{SPEC}"/>', "inertias", "missing"),
    (PARAMS.replace('value="0.5 0.5 0 0 0 100"', 'value="0.5 0.5 0 0"'), "inertias", "6 or"),
    (PARAMS.replace("k = 300.0", "k = -300.0"), "element_spec", "k"),
    (PARAMS + '<config key="tau_theta_max" value="-1"/>', "element_spec", "tau_theta_max"),
    (f'<config key="element_spec" value="{SPEC};{SPEC}"/>'
     '<config key="inertias" value="0.5 0.5 0 0 0 100"/>', "element_spec", "1 or 1"),
]


@pytest.mark.parametrize(("config", "attribute", "detail"), BAD_JOINTS)
def test_bad_joint_parameters_fail_at_load_naming_them(plugin, config, attribute, detail):
    with pytest.raises(ValueError) as exc:
        mujoco.MjModel.from_xml_string(_one_actuator(config))
    text = str(exc.value)
    assert attribute in text and detail in text, text


def test_joint_parameters_model_loads_and_runs_as_the_builtin(plugin):
    """A hand-written joint from parameters (the sea's numbers) swings as the built-in."""
    runs = []
    for config in ('<config key="joint" value="sea"/>',
                   PARAMS + '<config key="tau_theta_max" value="100"/>'):
        m = mujoco.MjModel.from_xml_string(_one_actuator(config))
        d = mujoco.MjData(m)
        d.qpos[0] = 0.3
        mujoco.mj_step(m, d, nstep=2000)
        runs.append(d.qpos.copy())
    assert abs(runs[0][0] - 0.3) > 1e-3
    np.testing.assert_array_equal(runs[0], runs[1])


def test_cli_export_resolves_a_joint_file(plugin, tmp_path, capsys):
    from varistiff.cli import main

    path = _renamed_joint_file(tmp_path, "qa_joint")
    out = tmp_path / "model.xml"
    argv = ["mujoco", "export", "--robot", "planar_2r", "--joints", f"{path},vs_joint"]
    assert main([*argv, "--controller", "pd", "--out", str(out)]) == 0
    text = out.read_text()
    assert 'key="element_spec"' in text and "quasi_antagonistic" in text
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nu == 2
    capsys.readouterr()
    lossy = _renamed_joint_file(tmp_path, "sea", "\n[dissipation]\nd_phi = 0.1\n")
    assert main(["mujoco", "export", "--robot", "planar_2r", "--joints", str(lossy), "--out",
                 str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "dissipation" in err, err


def _flags(xml: str) -> str:
    import re

    found = re.search(r"<flag ([^>]*)/>", xml)
    return found.group(1).strip() if found else ""


def test_export_prunes_only_stages_the_model_cannot_use(tmp_path):
    """export_mjcf disables contacts only when no two geoms can touch in any pose (MuJoCo
    must then find none in random poses of the unpruned model), the constraint solver and
    the passive forces only with them; an obstacle, a floor, arm7's folding links or
    prune=False keep everything on."""
    import re

    from varistiff.mujoco.export import Obstacle, unused_stages

    box = Obstacle((-0.4, 0.0, -0.93), (0.1, 0.4, 0.1))
    assert _flags(vs.mujoco.export_mjcf("planar_2r")) == (
        'contact="disable" constraint="disable" spring="disable" damper="disable"'
    )
    assert _flags(vs.mujoco.export_mjcf("planar_2r", prune=False)) == ""
    assert _flags(vs.mujoco.export_mjcf("planar_2r", obstacles=[box])) == ""
    assert _flags(vs.mujoco.export_mjcf("planar_2r", floor=True)) == ""
    assert _flags(vs.mujoco.export_mjcf("arm7")) == ""
    from varistiff.cli import main

    for extra, pruned in (([], True), (["--no-prune"], False)):
        out = tmp_path / "model.xml"
        assert main(["mujoco", "export", "--robot", "planar_2r", "--out", str(out), *extra]) == 0
        assert ('contact="disable"' in _flags(out.read_text())) == pruned
    rng = np.random.default_rng(7)
    for name in ("planar_2r", "arm7"):
        xml = vs.mujoco.export_mjcf(name, prune=False)
        xml = re.sub(r"<extension>.*?</extension>|<actuator>.*?</actuator>", "", xml, flags=re.S)
        m = mujoco.MjModel.from_xml_string(xml)
        d = mujoco.MjData(m)
        touched = 0
        for _ in range(400):
            d.qpos[:] = rng.uniform(-np.pi, np.pi, m.nq)
            mujoco.mj_forward(m, d)
            touched = max(touched, d.ncon)
        pruned = unused_stages(xml)
        assert (touched > 0) == (pruned == {}), (name, touched, pruned)
        # a joint damper keeps the passive forces; a joint limit the constraint solver
        damped = xml.replace('<joint name="joint1"', '<joint name="joint1" damping="0.1"')
        limited = xml.replace('<joint name="joint1"', '<joint name="joint1" range="-1 1"')
        if name == "planar_2r":
            assert set(unused_stages(damped)) == {"contact", "constraint"}
            assert set(unused_stages(limited)) == {"contact", "spring", "damper"}
            asset = '<asset><mesh file="nowhere.stl"/></asset>'
            mesh = xml.replace("<worldbody>", asset + "<worldbody>")
            assert unused_stages(mesh) == {}  # not compiled: nothing disabled


def test_pruned_export_steps_as_the_unpruned(plugin):
    """The stages the export disables change nothing: planar_2r's pd move at RK4 1 ms,
    pruned and not, gives the same qpos and actuator state to the last bit."""
    runs = []
    for prune in (True, False):
        xml = vs.mujoco.export_mjcf(
            "planar_2r", joints="qa_joint", controller="pd", preset=0.5, reference="step",
            q1=[0.2, 0.2], t0=0.05, move_duration=0.3, timestep=1e-3, prune=prune,
        )  # fmt: skip
        m = mujoco.MjModel.from_xml_string(xml)
        d = mujoco.MjData(m)
        out = []
        for _ in range(40):
            mujoco.mj_step(m, d, nstep=10)
            out.append(np.concatenate([d.qpos, d.qvel, d.act]))
        runs.append(np.array(out))
    assert np.abs(runs[0][-1, :2]).max() > 0.1  # it moved
    assert np.array_equal(runs[0], runs[1])
