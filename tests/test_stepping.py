"""Stepping a plant and a controller from Python (varistiff.stepping) reproduces
``vs.simulate``: the same core plant, integrator, clock and controller, so a 3 s run
stepped period by period equals the simulated one to rounding (1e-12 rad); the vector
plant's copies equal single plants; bad input is a typed error."""

from __future__ import annotations

import re

import numpy as np
import pytest
import varistiff as vs
from varistiff.errors import ParameterError, SimulationError

TOL = 1e-12  # rad: the runs are the same arithmetic; what differs is rounding only


def _step_joint(plant, ctrl, periods):
    q, theta = [], []
    for k in range(periods + 1):
        s = plant.state
        q.append(s.q)
        theta.append(s.theta)
        cmd = ctrl.step(plant.measure())
        if k < periods:
            plant.step(cmd)
    return np.array(q), np.array(theta)


@pytest.mark.parametrize("kind", ["state-feedback", "pd"])
def test_joint_stepped_for_3_s_equals_simulate(kind):
    kw = dict(preset=0.5, reference=vs.Step(q1=0.4, t0=0.2, duration=0.5))
    r = vs.simulate("vs_joint", kind, duration=3.0, **kw)
    plant, ctrl = vs.Plant("vs_joint", **kw), vs.Controller("vs_joint", kind, **kw)
    q, theta = _step_joint(plant, ctrl, 3000)
    assert np.max(np.abs(r["q"])) > 0.3  # the run moves
    assert np.max(np.abs(q - r["q"])) < TOL
    assert np.max(np.abs(theta - r["theta"])) < TOL
    assert plant.t == pytest.approx(3.0, abs=1e-12)


def test_joint_stepped_on_the_adaptive_integrator_equals_simulate():
    """The error-controlled pair steps a period at a time as the simulator's run does (its
    step-size memory kept over the periods): the same run, to rounding."""
    kw = dict(preset=0.5, reference=vs.Step(q1=0.4, t0=0.2, duration=0.5),
              integrator="adaptive", rtol=1e-8, atol=1e-10)
    r = vs.simulate("vs_joint", "state-feedback", duration=3.0, **kw)
    assert r.params["work"]["accepted"] < 2 * 3000  # the pair, not RK4's 30,000 steps
    plant = vs.Plant("vs_joint", **kw)
    ctrl = vs.Controller("vs_joint", "state-feedback", **kw)
    q, theta = _step_joint(plant, ctrl, 3000)
    assert np.max(np.abs(r["q"])) > 0.3
    assert np.max(np.abs(q - r["q"])) < TOL
    assert np.max(np.abs(theta - r["theta"])) < TOL


def test_joint_with_noise_and_testbed_equals_simulate():
    """The sensor's seeded noise and the test bed's plant, delay and friction as well."""
    kw = dict(testbed=True, reference=vs.Step(q1=0.3, t0=0.1, duration=0.3))
    r = vs.simulate("vs_joint", "state-feedback", duration=1.0, **kw)
    plant, ctrl = vs.Plant("vs_joint", **kw), vs.Controller("vs_joint", "state-feedback", **kw)
    q, _ = _step_joint(plant, ctrl, 1000)
    assert np.max(np.abs(q - r["q"])) < TOL


def _step_robot(plant, ctrl, steps: int) -> np.ndarray:
    """The link angles (n, steps + 1) of a robot plant stepped under ctrl, one control
    period per step, sampled at each control instant as simulate logs them."""
    q = []
    for k in range(steps + 1):
        q.append(plant.state.q)
        cmd = ctrl.step(plant.measure())
        if k < steps:
            plant.step(cmd)
    return np.array(q).T


def test_arm7_stepped_for_3_s_equals_simulate():
    arm = vs.robot("arm7")
    kw = dict(sampling_aware=True)  # arm7's stiff wrists need it at 1 kHz
    r = vs.simulate(arm, "state-feedback", duration=3.0, **kw)
    assert r.error is None
    plant, ctrl = vs.Plant(arm), vs.Controller(arm, "state-feedback", **kw)
    q = []
    for k in range(3001):
        q.append(plant.state.q)
        cmd = ctrl.step(plant.measure())
        if k < 3000:
            plant.step(cmd)
    q = np.array(q).T
    assert q.shape == (7, 3001)
    assert np.max(np.abs(r.joint("q"))) > 0.1
    assert np.max(np.abs(q - r.joint("q"))) < TOL


def test_robot_stepped_on_the_adaptive_integrator_equals_simulate():
    """A robot plant takes the adaptive pair and its tolerances as simulate does (issue
    31): planar_2r stepped period by period is simulate's adaptive run, to rounding."""
    arm = vs.robot("planar_2r")
    kw = dict(integrator="adaptive", rtol=1e-8, atol=1e-10)
    r = vs.simulate(arm, "state-feedback", duration=1.0, **kw)
    assert r.error is None and r.params["work"]["accepted"] < 2 * 1000  # not RK4's 10,000
    plant, ctrl = vs.Plant(arm, **kw), vs.Controller(arm, "state-feedback")
    q = _step_robot(plant, ctrl, 1000)
    assert np.max(np.abs(r.joint("q"))) > 0.1
    assert np.max(np.abs(q - r.joint("q"))) < TOL
    with pytest.raises(ParameterError, match="rtol"):
        vs.Plant(arm, integrator="adaptive", rtol=-1.0)


def test_state_is_typed_and_reset_restores_it():
    plant = vs.Plant("vs_joint", preset=0.3, log=5)
    s0 = plant.state
    assert isinstance(s0, vs.stepping.JointState) and s0.t == 0.0
    for _ in range(8):
        plant.step((0.5, s0.sigma))
    assert plant.state.theta > 0 and plant.t == pytest.approx(8e-3)
    assert plant.log["state"].shape == (5, 6)  # bounded: the last 5 steps
    assert plant.log["t"][-1] == pytest.approx(8e-3)
    plant.reset()
    assert plant.state == s0 and len(plant.log["t"]) == 0
    moved = vs.stepping.JointState(0.0, 0.1, 0.05, s0.sigma, 0.0, 0.0, 0.0)
    plant.reset(moved)
    assert plant.state.phi == pytest.approx(0.05)
    arm = vs.Plant(vs.robot("planar_2r"))
    st = arm.state
    assert st.n == 2 and st.joint(1).q == 0.0 and st.E_diss == 0.0


def test_noise_is_seeded_per_reset():
    plant = vs.Plant("vs_joint", noise=vs.SensorNoise(q_std=1e-3, seed=1))
    a = plant.measure().q
    plant.reset(seed=2)
    b = plant.measure().q
    plant.reset(seed=1)
    assert plant.measure().q == a != b


def test_bad_input_is_a_typed_error_and_divergence_keeps_the_last_state():
    plant = vs.Plant("vs_joint")
    sigma = plant.state.sigma
    with pytest.raises(ParameterError):
        plant.step((float("nan"), sigma))
    with pytest.raises(ParameterError, match="physics steps"):
        plant.step((0.0, sigma), duration=1.5e-4)
    with pytest.raises(ParameterError):
        plant.reset([0.0] * 5)
    with pytest.raises(ParameterError):
        vs.Plant("vs_joint", unknown=1)
    # a runaway torque on a free link: |dq| passes the divergence bound
    bang = vs.Plant("vs_joint")
    with pytest.raises(SimulationError, match="max_angle"):
        for _ in range(5000):  # the full torque on the free link
            bang.step((100.0, sigma))
    assert np.all(np.isfinite(bang.state.to_array()))


def _named_state(message: str) -> tuple[float, np.ndarray]:
    """The time and the (theta, q, dtheta, dq) blocks a divergence message names."""
    m = re.search(r"; state at t = (\S+) s: (.*)$", message)
    assert m, message
    blocks = re.findall(r"(theta|q|dtheta|dq) = \[?([^\]a-z]*?)\]? rad", m[2])
    assert [b[0] for b in blocks] == ["theta", "q", "dtheta", "dq"], message
    return float(m[1]), np.array([[float(x) for x in b[1].split(",")] for b in blocks])


@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
def test_a_stepped_plants_divergence_names_the_state_it_kept(integrator):
    """Issue 31: a stepped plant's divergence (joint, robot, a vector's copy) names the
    state it was left at, its last good step, and that state's time, inside the failed
    period, as a failed run's message does."""
    for model, tau in (("vs_joint", 100.0), (vs.robot("planar_2r"), np.array([0.0, 60.0]))):
        plant = vs.Plant(model, integrator=integrator)
        sd = plant.state.to_array().reshape(6, -1)[2].copy()
        command = (tau, sd[0] if np.ndim(tau) == 0 else sd)
        with pytest.raises(SimulationError) as info:
            for _ in range(20000):
                t_start = plant.t
                plant.step(command)
        t_state, named = _named_state(str(info.value))
        blocks = plant.state.to_array().reshape(6, -1)[[0, 1, 3, 4]]
        np.testing.assert_allclose(named, blocks, rtol=1e-5, atol=1e-9)
        assert t_start <= t_state <= t_start + 1e-3 + 1e-12, (t_start, str(info.value))
    vp = vs.VectorPlant([vs.joint("vs_joint")] * 2, preset=0.5, integrator=integrator)
    sigma = vp.states[0, 2]
    for _ in range(20000):
        vp.step(np.array([0.3, 100.0]), np.full(2, sigma))
        if vp.status[1]:
            break
    _, named = _named_state(vp.errors()[1])
    np.testing.assert_allclose(named[:, 0], vp.states[1, [0, 1, 3, 4]], rtol=1e-5, atol=1e-9)


def test_vector_plant_copy_equals_a_single_plant():
    arm = vs.robot("planar_2r")
    vp = vs.VectorPlant(arm, 3, preset=[1.0, 0.5, 0.2])
    single = vs.Plant(arm, preset=0.5)
    rng = np.random.default_rng(0)
    for _ in range(50):
        tau = rng.normal(0, 2.0, (3, 2))
        sd = vp.states[:, 4:6].copy()  # hold each copy's adjusters
        vp.step(tau, sd)
        single.step((tau[1], sd[1]))
        np.testing.assert_array_equal(vp.states[1], single.state.to_array())
    assert not np.array_equal(vp.states[0], vp.states[1])  # per-copy presets differ
    assert np.all(vp.status == 0)


def test_vector_plant_of_joints_with_per_copy_joints_and_divergence():
    joints = [vs.joint("vs_joint"), vs.joint("vs_joint")]
    vp = vs.VectorPlant(joints, preset=0.5)
    p = vs.Plant("vs_joint", preset=0.5)
    sigma = p.state.sigma
    for _ in range(5000):  # full torque on the free link of the second: |q| > 1e3 rad
        vp.step(np.array([0.3, 100.0]), np.full(2, sigma))
        p.step((0.3, sigma))
    np.testing.assert_array_equal(vp.states[0], p.state.to_array())
    assert list(vp.status) == [0, 1]  # the second diverged, the first runs on
    assert vp.errors()[1] is not None and np.all(np.isfinite(vp.states))
    vp.reset(mask=[False, True])
    assert list(vp.status) == [0, 0] and vp.states[1, 0] == 0.0
    with pytest.raises(ParameterError):
        vp.step(np.zeros(3), np.zeros(3))


def test_vector_plant_threads_give_the_same_states():
    arm = vs.robot("planar_2r")
    a = vs.VectorPlant(arm, 32, threads=1)
    b = vs.VectorPlant(arm, 32, threads=2)
    rng = np.random.default_rng(1)
    for _ in range(10):
        tau = rng.normal(0, 1.0, (32, 2))
        a.step(tau, a.states[:, 4:6])
        b.step(tau, b.states[:, 4:6])
    np.testing.assert_array_equal(a.states, b.states)


def test_robot_with_sensor_noise_stepped_equals_simulate():
    """The robot's sensor: one seeded stream, joint by joint, as the simulator's."""
    arm = vs.robot("planar_2r")
    noise = vs.SensorNoise(theta_std=1e-4, dtheta_std=1e-3, seed=4)  # PD reads the motors
    r = vs.simulate(arm, "pd", duration=1.0, noise=noise)
    plant, ctrl = vs.Plant(arm, noise=noise), vs.Controller(arm, "pd")
    assert np.max(np.abs(_step_robot(plant, ctrl, 1000) - r.joint("q"))) < TOL
    quiet = vs.simulate(arm, "pd", duration=1.0)
    assert np.max(np.abs(quiet.joint("q") - r.joint("q"))) > 1e-6  # the noise acts


def test_robot_controller_with_a_delay_stepped_equals_simulate():
    """delay_steps: the stepped controller's torques come out as late as simulate's."""
    arm = vs.robot("planar_2r")
    runs = {}
    for delay in (0, 3):
        r = vs.simulate(arm, "state-feedback", duration=1.0, delay_steps=delay)
        plant = vs.Plant(arm)
        ctrl = vs.Controller(arm, "state-feedback", delay_steps=delay)
        assert np.max(np.abs(_step_robot(plant, ctrl, 1000) - r.joint("q"))) < TOL
        runs[delay] = r.joint("q")
    assert np.max(np.abs(runs[3] - runs[0])) > 1e-4  # the delay acts
    with pytest.raises(ParameterError, match="delay_steps = 17"):
        vs.Controller(arm, "state-feedback", delay_steps=17)


def test_vector_plant_of_robots_with_per_copy_joints():
    arms = [vs.robot("planar_2r", joints="vs_joint"), vs.robot("planar_2r", joints="qa_joint")]
    vp = vs.VectorPlant(arms, preset=0.5)
    singles = [vs.Plant(a, preset=0.5) for a in arms]
    tau = np.array([[0.5, -0.2], [0.5, -0.2]])
    for _ in range(30):
        sd = vp.states[:, 4:6].copy()
        vp.step(tau, sd)
        for i, p in enumerate(singles):
            p.step((tau[i], sd[i]))
    for i, p in enumerate(singles):
        np.testing.assert_array_equal(vp.states[i], p.state.to_array())
    assert not np.array_equal(vp.states[0], vp.states[1])  # other joints, other motion
