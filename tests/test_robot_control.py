"""Control of a VSA arm (the paper's (12) on every joint, decentralised and modal): static
accuracy with gravity, the feed-forward through the springs, impact dissipation against
motor PD, the gains CLI and its coupled closed-loop damping."""

from __future__ import annotations

import json

import numpy as np
import pytest
import varistiff as vs
from varistiff.model.config import defaults
from varistiff.sim.robot import robot_gains

from . import coupled_loop
from .conftest import run_cli
from .one_link import one_link_robot


def _energy_decay_time(r: vs.RobotResult, fraction: float = 0.05) -> float:
    """Time from the energy peak until E_kin + E_pot - E(0) stays below ``fraction`` of it."""
    e = r["E_kin"] + r["E_pot"]
    e = e - e[0]
    k = int(np.argmax(e))
    above = np.nonzero(np.abs(e[k:]) > fraction * e[k])[0]
    return float(r["t"][k + above[-1]] - r["t"][k]) if len(above) else 0.0


@pytest.mark.parametrize("controller", ["state-feedback", "modal"])
@pytest.mark.parametrize("name", ["planar_2r", "arm7"])
def test_arm_comes_to_rest_at_q_d_with_gravity(name, controller):
    arm = vs.robot(name, joints="vs_joint")
    q1 = list(np.linspace(0.3, -0.2, arm.n))
    r = vs.simulate(arm, controller, preset=0.6, reference="step", q1=q1, t0=0.1,
                    move_duration=0.6, duration=6.0)
    assert r.completed, r.error
    err = np.abs(r.joint("q")[:, -1] - np.asarray(q1))
    assert np.max(err) < 1e-6, err
    # gravity really loads the springs at the target
    assert np.max(np.abs(r.joint("tau")[:, -1])) > 1.0


def test_feed_forward_through_the_springs_tracks_10x_better():
    arm = vs.robot("planar_2r", joints=["vs_joint", "qa_joint"])
    kw = dict(preset=0.5, reference="step", amplitude=0.3, t0=0.2, move_duration=1.0,
              duration=2.0)
    full = vs.simulate(arm, "state-feedback", feed_forward="full", **kw)
    none = vs.simulate(arm, "state-feedback", feed_forward="none", **kw)
    err = {k: np.max(np.abs(r.joint("q") - r.joint("q_d"))) for k, r in
           (("full", full), ("none", none))}
    assert err["full"] * 10.0 <= err["none"], err


@pytest.mark.parametrize("controller", ["state-feedback", "modal"])
def test_impact_energy_dissipates_3x_faster_than_motor_pd_on_arm7(controller):
    arm = vs.robot("arm7", joints="vs_joint")
    kw = dict(preset=0.5, reference="hold", duration=3.0, impact=(4, 30.0, 0.01),
              impact_time=0.2)
    sf = vs.simulate(arm, controller, **kw)
    pd = vs.simulate(arm, "pd", **kw)
    assert sf.completed and pd.completed
    t_sf, t_pd = _energy_decay_time(sf), _energy_decay_time(pd)
    assert t_sf > 0.0 and 3.0 * t_sf <= t_pd, (t_sf, t_pd)


def test_one_link_decentralised_and_modal_equal_the_single_joint(tmp_path):
    j = vs.joint("qa_joint")
    m, com = 1.0, 0.3
    arm = one_link_robot(tmp_path, j, m, com)
    # each design of the robot controllers is the single joint's of the same design (issue
    # 14; at this soft preset the robust design's floor is active)
    runs = {}
    for design in ("paper", "robust"):
        spec = vs.ControllerSpec(kind="state-feedback", design=design)
        single = vs.simulate(j, spec, preset=0.4, reference=vs.Step(0.0, 0.3, 0.2, 0.5),
                             gravity=vs.Gravity(mass=m, com=com, g=9.81), duration=1.5,
                             model="reduced")
        runs[design] = single["q"]
        for controller in ("state-feedback", "modal"):
            r = vs.simulate(arm, controller, design=design, preset=0.4, reference="step",
                            sampling_aware=False,
                            q1=[0.3], t0=0.2, move_duration=0.5, duration=1.5,
                            model="reduced")
            assert r.params["design"] == design
            assert np.max(np.abs(r["q_1"] - single["q"])) < 1e-8, (controller, design)
    assert np.max(np.abs(runs["paper"] - runs["robust"])) > 1e-4  # 2e-4 rad measured


def test_robot_default_design_is_the_cores_paper_design():
    """No design given: both scheduled controllers run the paper's design (the core's
    spec::ROBOT_DESIGN, docs/robustness.md "The multi-joint arms"); robust is another run."""
    arm = vs.robot("planar_2r", joints="vs_joint")
    kw = dict(preset=0.3, reference="hold", duration=0.6, impact=(1, 20.0, 0.01),
              impact_time=0.1, model="reduced")
    assert defaults("robot")["design"] == "paper"
    for controller in ("state-feedback", "modal"):
        r = vs.simulate(arm, controller, **kw)
        same = vs.simulate(arm, controller, design="paper", **kw)
        other = vs.simulate(arm, controller, design="robust", **kw)
        assert np.array_equal(r["q_1"], same["q_1"]), controller
        assert np.max(np.abs(r["q_1"] - other["q_1"])) > 1e-4, controller
    with pytest.raises(vs.ParameterError, match="design"):
        vs.simulate(arm, "state-feedback", design="fast", **kw)


def test_gains_cli_prints_the_matrices_and_the_coupled_damping():
    p = run_cli("gains", "--robot", "planar_2r", "--joints", "vs_joint", "--preset", "0.5",
                "--q", "0.3,-0.8", "--controller", "modal", "--no-sampling-aware", "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    for key in ("Kp", "Kd", "Kt", "Ks", "M", "B", "K", "dg_dq"):
        assert np.asarray(d[key]).shape == (2, 2), key
    assert np.allclose(np.asarray(d["K"]), np.diag(np.diag(d["K"])))
    # the modal design is exact on the coupled loop: every eigenvalue at 1/sqrt(2)
    assert min(d["damping"]) > 0.707 - 1e-6
    dec = robot_gains(vs.robot("planar_2r"), [0.3, -0.8], 0.5, "state-feedback",
                      sampling_aware=False)
    assert np.allclose(dec["Kp"], np.diag(np.diag(dec["Kp"])))  # decentralised: diagonal
    assert min(dec["damping"]) < min(d["damping"])  # and it damps the coupled loop less
    # whether a bound changed the design, per mode / per joint (the modal design has none)
    assert d["bounds_active"] == [False, False]
    assert len(dec["bounds_active"]) == 2 and all(isinstance(a, bool) for a in dec["bounds_active"])
    text = run_cli("gains", "--robot", "planar_2r", "--preset", "0.5", "--q", "0.3,-0.8")
    assert text.returncode == 0 and "bounds active: " in text.stdout, text.stderr


def test_gains_reports_an_active_bound_of_the_decentralised_design():
    """A strong stabilising gravity stiffness wants kp < 0 on the shoulder of planar_2r
    hanging down (q = 0) at a soft preset: the sign bound kp >= 0 binds there and
    robot_gains says so; at a stiff preset it does not."""
    arm = vs.robot("planar_2r", joints="qa_joint")
    soft = robot_gains(arm, [0.0, 0.0], 0.1, "state-feedback", design="paper")
    stiff = robot_gains(arm, [0.0, 0.0], 1.0, "state-feedback", design="paper")
    assert soft["bounds_active"][0] and np.asarray(soft["Kp"])[0, 0] >= 0.0
    assert not any(stiff["bounds_active"])


def test_damping_reported_is_that_of_an_independent_linearisation():
    """Rebuild the coupled closed loop from the printed matrices (numpy) and compare."""
    d = robot_gains(vs.robot("planar_2r", joints="qa_joint"), [0.2, 0.5], 0.7, "modal")
    xi = coupled_loop.damping(np.linalg.eigvals(coupled_loop.state_matrix(d)))
    np.testing.assert_allclose(xi, d["damping"], atol=1e-8)


@pytest.mark.parametrize(
    "args",
    [
        ("--robot", "planar_2r", "--q", "0.1"),
        ("--robot", "planar_2r", "--q", "a,b"),
        ("--robot", "nowhere.urdf"),
    ],
)
def test_gains_cli_bad_input_exits_2(args):
    p = run_cli("gains", *args, "--preset", "0.5", "--json")
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr


@pytest.mark.parametrize("gravity", [None, "desired"])
def test_total_stiffness_mode_comes_to_rest_at_q_d_with_gravity(gravity):
    """(15)-(17) on every joint, gravity compensated online (the default with k_tot) or at
    q_d: the arm rests at q_d, and every joint's sigma_d left the start preset for the one
    its load and k_tot need. (On arm7 the online mode converges too, but slowly: a
    shoulder-elbow mode decays as exp(-0.53 t) at these k_tot, the inertia coupling the
    decentralised design neglects, see docs/control.md Sec. 8 and the Rust test
    arm7_online_total_stiffness_rests_at_q_d_and_deflects_by_k_tot.)"""
    arm = vs.robot("planar_2r", joints="vs_joint")
    q1 = list(np.linspace(0.3, -0.2, arm.n))
    k_tot = list(np.linspace(80.0, 40.0, arm.n))
    r = vs.simulate(arm, "state-feedback", preset=1.0, reference="step", q1=q1, t0=0.1,
                    move_duration=0.6, duration=5.0, k_tot=k_tot,
                    gravity_compensation=gravity)
    assert r.completed, r.error
    err = np.abs(r.joint("q")[:, -1] - np.asarray(q1))
    assert np.max(err) < 1e-6, err
    sigma = r.joint("sigma")
    assert np.all(np.abs(sigma[:, -1] - sigma[:, 0]) > 1e-4)
    with pytest.raises(vs.ParameterError, match="k_tot"):
        vs.simulate(arm, "fixed-gain", duration=0.1, k_tot=k_tot)
    with pytest.raises(vs.ParameterError, match="gravity_compensation"):
        vs.simulate(arm, "state-feedback", duration=0.1, gravity_compensation="sometimes")


def test_modal_total_stiffness_mode_rests_at_q_d_with_gravity():
    """The modal design in total-stiffness mode (each mode tied to [T' K_tot T]_ii, gravity
    online by default with k_tot): planar_2r rests at q_d within 1e-6 rad after a move and
    its adjusters leave the start preset (the static stiffness is tested in the core,
    robot/tests/modal_total_stiffness.rs)."""
    arm = vs.robot("planar_2r", joints="vs_joint")
    q1 = [0.3, -0.2]
    k_tot = [80.0, 40.0]
    r = vs.simulate(arm, "modal", preset=1.0, reference="step", q1=q1, t0=0.1,
                    move_duration=0.6, duration=5.0, k_tot=k_tot, mech_ratio=3.0)
    assert r.completed, r.error
    err = np.abs(r.joint("q")[:, -1] - np.asarray(q1))
    assert np.max(err) < 1e-6, err
    sigma = r.joint("sigma")
    assert np.all(np.abs(sigma[:, -1] - sigma[:, 0]) > 1e-4)


def test_robot_controller_kinds_come_from_the_core():
    """The robot controller names are the core's (``RobotControllerKind``): an unknown one
    is an error listing every valid one, at the Python API and in the core's spec; the spec
    parsed from nothing is the core's default; exactly the scheduled kinds have a gain
    design."""
    from varistiff import _core
    from varistiff.sim import robot as R

    names = list(_core.config_defaults()["robot_controller_kinds"])
    assert names == list(R.ROBOT_CONTROLLERS) and defaults("robot")["controller"] in names
    arm = vs.robot("planar_2r")
    for call in (lambda: vs.simulate(arm, "fixed_gain", duration=0.01),
                 lambda: _core.parse_config("robot_controller", {"kind": "fixed_gain"})):
        with pytest.raises(vs.ParameterError) as e:
            call()
        assert all(n in str(e.value) for n in names), str(e.value)
    echo = _core.parse_config("robot_controller", {})
    assert echo == defaults("robot_controller")
    with pytest.raises(vs.ParameterError, match="kpp"):
        _core.parse_config("robot_controller", {"kpp": [1.0, 1.0]})
    for name in names:
        if name in R.SCHEDULED_ROBOT_CONTROLLERS:
            g = robot_gains(arm, [0.2, 0.3], 0.8, name, sampling_aware=False)
            assert min(g["damping"]) > 0.0, (name, g["damping"])  # a stable coupled loop
        else:
            with pytest.raises(vs.ParameterError, match="no gain design"):
                robot_gains(arm, [0.2, 0.3], 0.8, name)
