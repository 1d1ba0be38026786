"""The sampled arm loop and the sampling-aware design: ``sampled_damping`` against an
independent one-period integration (SciPy) of the linearised loop with its torque held,
the design's sampled eigenvalues, and arm7's light wrist at 1 kHz, which limit-cycles
under the paper's continuous design at the stiffest preset and rests under the
sampling-aware one."""

from __future__ import annotations

import json

import numpy as np
import pytest
import varistiff as vs
from scipy.integrate import solve_ivp
from varistiff.sim.robot import robot_gains

from . import coupled_loop
from .conftest import run_cli
from .one_link import one_link_robot

Q7 = [0.3 - 0.5 * i / 6 for i in range(7)]
XI = 1.0 / np.sqrt(2.0)


def _one_period_map(d: dict, dt: float) -> np.ndarray:
    """Column j: the linearised loop from e_j over one period with the motor torque of
    e_j held (x' = A_p x + (A - A_p) x_0), integrated by DOP853."""
    a, a_p = coupled_loop.state_matrix(d), coupled_loop.state_matrix(d, with_gains=False)
    m = a.shape[0]
    cols = []
    for j in range(m):
        x0 = np.eye(m)[j]
        held = (a - a_p) @ x0
        sol = solve_ivp(lambda _t, x, u=held: a_p @ x + u, (0.0, dt), x0, method="DOP853",
                        rtol=1e-12, atol=1e-14)
        cols.append(sol.y[:, -1])
    return np.column_stack(cols)


@pytest.mark.parametrize("sampling_aware", [False, True])
@pytest.mark.parametrize("controller", ["state-feedback", "modal"])
def test_sampled_damping_is_that_of_an_independent_one_period_integration(
    controller, sampling_aware
):
    arm = vs.robot("arm7", joints="vs_joint")
    d = robot_gains(arm, Q7, 0.6, controller, control_rate=1000.0,
                    sampling_aware=sampling_aware)
    z = np.linalg.eigvals(_one_period_map(d, 1e-3))
    xi = coupled_loop.damping(np.log(z.astype(complex)) / 1e-3)
    np.testing.assert_allclose(xi, d["sampled_damping"], atol=1e-6)
    assert d["control_rate"] == 1000.0 and d["sampling_aware"] == sampling_aware


def test_sampling_aware_design_keeps_the_damping_of_the_sampled_arm_loop():
    """arm7 at the stiffest preset, 1 kHz: the continuous designs' sampled loops are
    unstable; the sampling-aware modal design has every sampled eigenvalue at the target
    1/sqrt(2), the decentralised one the damping its continuous design has in continuous
    time (limited by the coupling, not by the sampling)."""
    arm = vs.robot("arm7", joints="vs_joint")
    for controller in ("state-feedback", "modal"):
        cont = robot_gains(arm, Q7, 1.0, controller, sampling_aware=False)
        aware = robot_gains(arm, Q7, 1.0, controller, sampling_aware=True)
        assert min(cont["sampled_damping"]) < 0.0, controller
        if controller == "modal":
            np.testing.assert_allclose(aware["sampled_damping"], XI, atol=1e-4)
        else:
            assert min(aware["sampled_damping"]) >= 0.95 * min(cont["damping"])
        # the decentralised gains stay diagonal, and differ where the poles are fast
        kp_c, kp_a = np.diag(cont["Kp"]), np.diag(aware["Kp"])
        assert abs(kp_a[6] - kp_c[6]) > 0.5 * abs(kp_c[6]) or controller == "modal"
    # a finer rate needs less correction: the design tends to the continuous one
    fine = robot_gains(arm, Q7, 1.0, "state-feedback", control_rate=1e5, sampling_aware=True)
    kp = np.diag(robot_gains(arm, Q7, 1.0, "state-feedback", sampling_aware=False)["Kp"])
    assert np.max(np.abs(np.diag(fine["Kp"]) / kp - 1.0)) < 0.02


@pytest.mark.parametrize("controller", ["state-feedback", "modal"])
def test_wrist_rests_at_1_khz_with_the_sampling_aware_design(controller):
    """The report's arm7 case (stiffest preset, point-to-point, 1 kHz, full model): under
    the continuous design the wrist motor saturates in a limit cycle; sampling-aware, it
    rests."""
    arm = vs.robot("arm7", joints="vs_joint")
    q1 = list(np.linspace(0.3, -0.2, 7))
    kw = dict(preset=1.0, reference="step", q1=q1, t0=0.1, move_duration=0.6, duration=4.0)
    runs = {sa: vs.simulate(arm, controller, sampling_aware=sa, **kw) for sa in (False, True)}
    limit = float(arm.joints[6].inertias["tau_theta_max"])
    last = {sa: r["t"] >= 3.0 for sa, r in runs.items()}
    # the wrist's speed swing: a limit cycle's is ~0.2 rad/s whatever the rounding (its
    # angle swing, 2e-5 to 1e-4 rad, is chaotic and moves with the last bit); at rest ~1e-9
    ptp = {sa: np.ptp(r["dq_7"][last[sa]]) for sa, r in runs.items()}
    tau = {sa: np.max(np.abs(r["tau_m_7"][last[sa]])) for sa, r in runs.items()}
    assert ptp[False] > 1e-2 and ptp[True] < 1e-6, ptp
    assert tau[False] >= limit * (1 - 1e-12) and tau[True] < 0.5 * limit, (tau, limit)
    assert runs[True].params["sampling_aware"] is True


def test_gains_cli_prints_the_sampled_damping():
    p = run_cli("gains", "--robot", "arm7", "--preset", "1.0", "--q", ",".join(map(str, Q7)),
                "--controller", "modal", "--control-rate", "2000", "--sampling-aware", "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["control_rate"] == 2000.0 and d["sampling_aware"] is True
    assert len(d["sampled_damping"]) == 28
    np.testing.assert_allclose(d["sampled_damping"], XI, atol=1e-4)
    text = run_cli("gains", "--robot", "planar_2r", "--preset", "0.5", "--q", "0.3,-0.8")
    assert text.returncode == 0 and "sampled damping at 1000 Hz" in text.stdout, text.stderr


@pytest.mark.parametrize("rate", ["-5", "0", "nan"])
def test_gains_cli_bad_control_rate_exits_2(rate):
    p = run_cli("gains", "--robot", "planar_2r", "--preset", "0.5", "--control-rate", rate)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and "control" in p.stderr, p.stderr


def test_simulate_cli_runs_the_sampling_aware_design(tmp_path):
    p = run_cli("simulate", "--robot", "planar_2r", "--controller", "modal", "--sampling-aware",
                "--duration", "0.2", "--no-plot", "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "trajectory.csv").exists()


def test_robot_controller_takes_the_sampling_aware_design():
    """The stepping controller (``RobotController``) with the same option: its torques
    equal the simulation's first step."""
    from varistiff import _core

    arm = vs.robot("planar_2r", joints="vs_joint")
    sigma = arm.sigma_from_fraction(1.0)
    args = (str(arm.urdf), [j._core for j in arm.joints], sigma, [0.0, 0.0])
    spec = {"kind": "state-feedback", "sampling_aware": False}
    plain = _core.RobotController(*args, spec)
    aware_spec = dict(spec, sampling_aware=True)
    aware = _core.RobotController(*args, aware_spec, control_rate=200.0)
    x = np.array([0.01, -0.02])
    zero = np.zeros(2)
    t_plain = plain.step(0.0, x, zero, np.asarray(sigma), zero, zero)
    t_aware = aware.step(0.0, x, zero, np.asarray(sigma), zero, zero)
    assert np.all(np.isfinite(t_aware)) and not np.allclose(t_plain, t_aware)
    with pytest.raises(vs.ParameterError, match="control_rate"):
        _core.RobotController(*args, aware_spec, control_rate=-1.0)


def test_one_link_sampling_aware_robot_equals_the_single_joint(tmp_path):
    """The single joint is the one-link robot under the sampling-aware design too (both
    robot designs, at a slow 100 Hz where it differs from the continuous one)."""
    j = vs.joint("qa_joint")
    m, com = 1.0, 0.3
    arm = one_link_robot(tmp_path, j, m, com)
    kw = dict(preset=0.4, duration=1.5, model="reduced", control_rate=100.0)
    single = {
        sa: vs.simulate(j, vs.ControllerSpec(kind="state-feedback", design="paper",
                                             sampling_aware=sa),
                        reference=vs.Step(0.0, 0.3, 0.2, 0.5),
                        gravity=vs.Gravity(mass=m, com=com, g=9.81), **kw)["q"]
        for sa in (False, True)
    }
    for controller in ("state-feedback", "modal"):
        r = vs.simulate(arm, controller, design="paper", sampling_aware=True, reference="step",
                        q1=[0.3], t0=0.2, move_duration=0.5, **kw)
        assert np.max(np.abs(r["q_1"] - single[True])) < 1e-8, controller
    assert np.max(np.abs(single[True] - single[False])) > 1e-5
