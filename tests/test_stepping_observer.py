"""The collision observer in the stepping API (docs/stepping.md, docs/safety.md): a stepped
``vs.Controller(robot, kind, observer=..., reaction=...)`` beside a ``vs.Plant`` with an
impact reproduces ``vs.simulate(..., observer=..., reaction=...)`` of the same run (the
residual at every control step, the detection, the link angles), for planar_2r and for the
joint as the one-link robot; each reaction changes the command as the core's does, from
the step after the detection; bad settings are typed errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
import varistiff as vs
from varistiff import _core
from varistiff.errors import ParameterError
from varistiff.model.rigid_body import load_rigid_body

TOL = 1e-12  # the same arithmetic on the same measurements: rounding only
IMPACT_T, WIDTH = 0.3, 0.02
REACTIONS = ("none", "stiffness", "float", "retract")


def _planar(**extra):
    """planar_2r holding q0 under the motor PD, a 20 N m, 20 ms pulse on joint 2."""
    kw = dict(q0=[0.3, -0.2], model="reduced")
    plant_kw = dict(kw, impact=(2, 20.0, WIDTH), impact_time=IMPACT_T)
    ctrl_kw = dict(kw, reference="hold", **extra)
    return vs.robot("planar_2r"), "pd", plant_kw, ctrl_kw


def _one_link(tmp_path, **extra):
    """The joint as the one-link robot (2 kg at 0.3 m) moving 0.3 rad under state
    feedback, a 5 N m, 20 ms pulse during the move."""
    arm = vs.one_link_robot("vs_joint", tmp_path / "one_link.urdf", mass=2.0, com=0.3)
    kw = dict(preset=0.5, model="reduced")
    plant_kw = dict(kw, impact=(1, 5.0, WIDTH), impact_time=IMPACT_T)
    ctrl_kw = dict(kw, reference="step", amplitude=0.3, t0=0.1, move_duration=0.4, **extra)
    return arm, "state-feedback", plant_kw, ctrl_kw


def _step(arm, kind, plant_kw, ctrl_kw, periods, **ctrl_extra):
    """Steps plant and controller; per period: t, the measurement, the command, r, r_f."""
    plant = vs.Plant(arm, **plant_kw)
    ctrl = vs.Controller(arm, kind, **ctrl_kw, **ctrl_extra)
    out = dict(t=[], q=[], meas=[], tau=[], sigma_d=[], r=[], r_f=[])
    for k in range(periods + 1):
        out["q"].append(plant.state.q.copy())
        m = plant.measure()
        cmd = ctrl.step(m)
        out["t"].append(m.t)
        out["meas"].append(m)
        out["tau"].append(np.array(cmd.tau_theta))
        out["sigma_d"].append(np.array(cmd.sigma_d))
        if ctrl.has_observer:
            out["r"].append(ctrl.residual)
            out["r_f"].append(ctrl.residual_filtered)
        if k < periods:
            plant.step(cmd)
    return {k: (v if k == "meas" else np.array(v)) for k, v in out.items()}, ctrl


def _simulated(arm, kind, plant_kw, ctrl_kw, observer, reaction, duration):
    kw = {**plant_kw, **ctrl_kw}
    return vs.simulate(arm, kind, duration=duration, observer=observer, reaction=reaction,
                       **kw)


@pytest.mark.parametrize("case", ["planar_2r", "joint"])
@pytest.mark.parametrize("reaction", REACTIONS)
def test_stepped_observer_reproduces_simulate(case, reaction, tmp_path):
    setup = _planar() if case == "planar_2r" else _one_link(tmp_path)
    arm, kind, plant_kw, ctrl_kw = setup
    threshold = 2.0 if case == "planar_2r" else 0.5
    obs = vs.Observer(gain=50.0, threshold=threshold)
    duration = 0.45
    res = _simulated(arm, kind, plant_kw, ctrl_kw, obs, reaction, duration)
    periods = round(duration * 1000)
    got, ctrl = _step(arm, kind, plant_kw, ctrl_kw, periods, observer=obs, reaction=reaction)
    assert np.array_equal(got["t"], np.asarray(res["t"]))
    for i in range(arm.n):
        r_sim = np.asarray(res[f"r_{i + 1}"])
        assert np.max(np.abs(got["r"][:, i] - r_sim)) <= TOL * max(1.0, np.max(np.abs(r_sim)))
    assert np.max(np.abs(got["q"].T - res.joint("q"))) < TOL
    c, d = res.params["collision"], ctrl.detection
    assert c["detected"] and d is not None
    assert d.t == c["t_detect"] and d.joint == c["joint"] and d.sign == c["sign"]
    impact_joint = plant_kw["impact"][0]
    assert d.joint == impact_joint and d.sign == 1.0  # the pulse is positive
    assert IMPACT_T <= d.t < IMPACT_T + 0.01  # within 10 ms of the impact's start
    k = int(np.argmin(np.abs(got["t"] - d.t)))
    assert abs(got["r_f"][k, d.joint - 1]) > threshold
    assert np.all(np.abs(got["r_f"][:k]) <= threshold)
    assert np.array_equal(ctrl.threshold, [threshold] * arm.n)
    # reset forgets the observer: the same run again gives the same residual
    ctrl.reset()
    assert ctrl.detection is None and ctrl.peak_ratio == 0.0


def _reference_run(tmp_path, case, reaction):
    """The stepped run with an observer and ``reaction``, its detection index, and the
    robot's pieces."""
    arm, kind, plant_kw, ctrl_kw = _planar() if case == "planar_2r" else _one_link(tmp_path)
    obs = vs.Observer(threshold=2.0 if case == "planar_2r" else 0.5)
    got, ctrl = _step(arm, kind, plant_kw, ctrl_kw, 450, observer=obs, reaction=reaction)
    k = int(np.argmin(np.abs(got["t"] - ctrl.detection.t)))
    return arm, kind, ctrl_kw, got, ctrl, k


def _plain_commands(arm, kind, ctrl_kw, meas, reference=None):
    """A controller without observer on the same measurements (fresh, stepped in order)."""
    plain = vs.Controller(arm, kind, **ctrl_kw)
    out = [plain.step(m, reference) for m in meas]
    return (np.array([np.array(c.tau_theta) for c in out]),
            np.array([np.array(c.sigma_d) for c in out]))


@pytest.mark.parametrize("case", ["planar_2r", "joint"])
def test_each_reaction_changes_the_command_from_the_next_step(case, tmp_path):
    runs = {r: _reference_run(tmp_path, case, r) for r in REACTIONS}
    arm, kind, ctrl_kw, got, ctrl, k = runs["none"]
    # none: the controller's own commands, detection or not
    tau, sd = _plain_commands(arm, kind, ctrl_kw, got["meas"])
    assert np.array_equal(tau, got["tau"]) and np.array_equal(sd, got["sigma_d"])
    for reaction in ("stiffness", "float", "retract"):
        arm, kind, ctrl_kw, got, ctrl, k = runs[reaction]
        tau, sd = _plain_commands(arm, kind, ctrl_kw, got["meas"])
        # up to and including the detecting step: the controller's own command
        assert np.array_equal(tau[:k + 1], got["tau"][:k + 1]), reaction
        assert np.array_equal(sd[:k + 1], got["sigma_d"][:k + 1]), reaction
        after = slice(k + 1, None)
        if reaction == "stiffness":
            # every adjuster to its softest preset; the motor command stays the controller's
            softest = np.array(arm.sigma_from_fraction(0.0))
            assert np.all(got["sigma_d"][after] == softest)
            assert not np.allclose(sd[after], softest)
            assert np.array_equal(tau[after], got["tau"][after])
        elif reaction == "float":
            # the motor torque is gravity only, g(q) at the measured q (the rigid model's)
            rigid = load_rigid_body(arm.urdf)
            g = np.array([rigid.gravity(np.asarray(m.q)) for m in got["meas"][after]])
            assert np.max(np.abs(got["tau"][after] - g)) < 1e-9
            assert np.max(np.abs(tau[after] - g)) > 0.1  # the PD would command otherwise
            if case == "joint":  # the one-link robot's gravity, m |g| com sin q
                g0 = np.linalg.norm(rigid.gravity_vector)
                q = np.array([m.q[0] for m in got["meas"][after]])
                assert np.max(np.abs(got["tau"][after, 0] - 2.0 * g0 * 0.3 * np.sin(q))) < 1e-9
        else:
            # the link references moved by 0.1 rad along r_f / max |r_f| at detection, held
            m, r = got["meas"][k], got["r_f"][k]
            q_ret = np.asarray(m.q) + 0.1 * r / np.max(np.abs(r))
            plain = vs.Controller(arm, kind, **ctrl_kw)
            for j in range(k + 1):  # the same history (the scheduler's warm start)
                plain.step(got["meas"][j])
            tau_r = np.array([np.array(plain.step(mm, q_ret).tau_theta)
                              for mm in got["meas"][k + 1:]])
            assert np.array_equal(tau_r, got["tau"][after])
            assert np.max(np.abs(tau[after] - got["tau"][after])) > 0.1


def test_bad_observer_settings_are_typed_errors(tmp_path):
    arm = vs.robot("planar_2r")
    for gain in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ParameterError, match="gain") as e:
            vs.Observer(gain=gain, threshold=1.0)
        assert e.value.parameter == "observer.gain" and e.value.valid_min == 0.0
    for thr in (math.nan, 0.0, -2.0, [1.0, math.nan]):
        with pytest.raises(ParameterError, match="threshold") as e:
            vs.Observer(threshold=thr)
        assert e.value.parameter == "observer.threshold"
    with pytest.raises(ParameterError, match="auto"):
        vs.Controller(arm, "pd", observer=vs.Observer())  # no calibration when stepping
    with pytest.raises(ParameterError, match="2 joints"):
        vs.Controller(arm, "pd", observer=vs.Observer(threshold=[1.0, 2.0, 3.0]))
    with pytest.raises(ParameterError, match="needs an observer"):
        vs.Controller(arm, "pd", reaction="float")
    with pytest.raises(ParameterError, match="unknown"):
        vs.Controller(arm, "pd", observer=vs.Observer(threshold=1.0), reaction="brake")
    with pytest.raises(ParameterError, match="one_link_robot"):
        vs.Controller("vs_joint", "pd", observer=vs.Observer(threshold=1.0))
    # the core checks its own settings too (the glue passes them through)
    urdf = str(arm.urdf)
    joints = [j._core for j in arm.joints]
    for gain, thr in ((0.0, [1.0, 1.0]), (50.0, [1.0, math.nan]), (50.0, [1.0, -1.0])):
        with pytest.raises(ParameterError) as e:
            _core.RobotController(urdf, joints, [1.0, 1.0], [0.0, 0.0], "pd",
                                  observer_gain=gain, observer_threshold=thr)
        assert e.value.parameter is not None and e.value.value is not None
    # no observer: nothing to read
    plain = vs.Controller(arm, "pd")
    assert not plain.has_observer and plain.residual is None and plain.detection is None
    with pytest.raises(ParameterError, match="impact joint 3"):
        vs.Plant(arm, impact=(3, 1.0, 0.01))


def test_stepped_calibration_gives_simulates_auto_thresholds():
    """A collision-free stepped run with an infinite threshold, then auto_threshold(): the
    core's rule on the same residual simulate's "auto" calibrates on (sensor noise makes
    the thresholds more than the floor); the run with them is simulate's "auto" run."""
    noise = vs.SensorNoise(q_std=2e-5, dq_std=2e-3, theta_std=2e-5, dtheta_std=2e-3, seed=3)
    arm, kind, plant_kw, ctrl_kw = _planar()
    plant_kw = dict(plant_kw, noise=noise)
    res = _simulated(arm, kind, plant_kw, ctrl_kw, vs.Observer(threshold="auto"), "float",
                     0.45)
    free_kw = {k: v for k, v in plant_kw.items() if k not in ("impact", "impact_time")}
    _got, calib = _step(arm, kind, free_kw, ctrl_kw, 450,
                        observer=vs.Observer(threshold=math.inf))
    assert calib.detection is None
    thr = calib.auto_threshold()
    want = np.asarray(res.params["collision"]["threshold"])
    assert np.all(want > 0.05) and np.max(np.abs(thr - want)) <= 1e-12 * np.max(want)
    got, ctrl = _step(arm, kind, plant_kw, ctrl_kw, 450,
                      observer=vs.Observer(threshold=tuple(thr)), reaction="float")
    c = res.params["collision"]
    assert ctrl.detection.t == c["t_detect"] and ctrl.detection.joint == c["joint"]
    assert np.max(np.abs(got["q"].T - res.joint("q"))) < TOL
    ctrl.reset()
    assert np.all(ctrl.auto_threshold() == 0.05)  # nothing seen since the reset: the floor
    with pytest.raises(ParameterError, match="single robot Plant"):
        vs.VectorPlant(arm, 2, impact=(1, 1.0, 0.01))
    # the observer integrates over time: a measurement must come after the last one
    ctrl = vs.Controller(arm, "pd", observer=vs.Observer(threshold=1.0))
    m = vs.Plant(arm).measure()
    ctrl.step(m)
    with pytest.raises(ParameterError, match="must increase"):
        ctrl.step(m)


def test_stepped_band_pass_equals_simulates():
    """Observer(band=...): the stepped filtered residual is simulate's r_bp_i."""
    arm, kind, plant_kw, ctrl_kw = _planar()
    obs = vs.Observer(threshold=2.0, band=(2.0, 40.0))
    res = _simulated(arm, kind, plant_kw, ctrl_kw, obs, "stiffness", 0.45)
    got, ctrl = _step(arm, kind, plant_kw, ctrl_kw, 450, observer=obs, reaction="stiffness")
    for i in range(arm.n):
        bp = np.asarray(res[f"r_bp_{i + 1}"])
        assert np.max(np.abs(got["r_f"][:, i] - bp)) <= TOL * max(1.0, np.max(np.abs(bp)))
        assert np.max(np.abs(got["r_f"][:, i] - got["r"][:, i])) > 0.1 * np.max(np.abs(bp))
    assert ctrl.detection.t == res.params["collision"]["t_detect"]


def test_a_stepped_torque_sensor_observer_is_simulates(tmp_path):
    """Observer(torque="sensor") in the stepping API: fed the plant's joint-torque reading
    (Plant.joint_torque) at each step, the residual is simulate's sensor-fed one; with the
    spring damping in the plant only, it differs from the deflection path's by far more
    than rounding (the sensor reads the damping, the element model does not)."""
    arm, kind, plant_kw, ctrl_kw = _planar()
    plant_kw = dict(plant_kw, spring_damping=0.5)
    obs = vs.Observer(gain=50.0, threshold=math.inf, torque="sensor")
    duration, periods = 0.45, 450
    res = _simulated(arm, kind, plant_kw, ctrl_kw, obs, "none", duration)
    plant, ctrl = vs.Plant(arm, **plant_kw), vs.Controller(arm, kind, **ctrl_kw, observer=obs)
    deflection = vs.Controller(arm, kind, **ctrl_kw,
                               observer=vs.Observer(gain=50.0, threshold=math.inf))
    r, r_defl = [], []
    for k in range(periods + 1):
        m = plant.measure()
        cmd = ctrl.step(m, joint_torque=plant.joint_torque())
        deflection.step(m)
        r.append(ctrl.residual)
        r_defl.append(deflection.residual)
        if k < periods:
            plant.step(cmd)
    r, r_defl = np.array(r), np.array(r_defl)
    want = np.column_stack([res[f"r_{i + 1}"] for i in range(arm.n)])
    peak = np.max(np.abs(want))
    assert peak > 1.0  # the 20 N m pulse, lagged
    assert np.max(np.abs(r - want)) <= TOL * peak
    assert np.max(np.abs(r - r_defl)) > 1e3 * TOL * peak
    # the sensor is required by, and only for, a sensor-fed observer
    for bad, kw in ((ctrl, {}), (deflection, dict(joint_torque=plant.joint_torque())),
                    (ctrl, dict(joint_torque=[1.0]))):
        with pytest.raises(ParameterError, match="torque") as e:
            bad.step(plant.measure(), **kw)
        assert e.value.parameter == "joint_torque", e.value
