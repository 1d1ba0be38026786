"""The arm benchmark's scheduled controllers (issue 11, Speed): our robot controller stepped
from Python (``_core.RobotController``) while Pinocchio or MuJoCo integrate the plant gives
the run of ``vs.simulate``; times are measured by ``varistiff bench``, never here."""

from __future__ import annotations

import time

import numpy as np
import pytest
import varistiff as vs
from varistiff import _core
from varistiff.bench.arm import (
    AGREEMENT,
    SCHEDULED_CASE,
    Case,
    controlled_mujoco_loop,
    controlled_pinocchio_loop,
    scheduled,
)


@pytest.mark.parametrize("kind", ["state-feedback", "modal", "pd"])
@pytest.mark.parametrize("name", ["planar_2r", "arm7"])
def test_our_controller_on_a_pinocchio_plant_is_vs_simulate(name, kind):
    pytest.importorskip("pinocchio")
    case = Case(name, **SCHEDULED_CASE)
    run = case.ours(0.4, kind)
    assert run.completed, run.error
    ours = run.joint("q")
    theirs = controlled_pinocchio_loop(case, 0.4, kind)
    assert np.ptp(ours) > 0.02, "the arm moves"
    np.testing.assert_allclose(theirs, ours, rtol=0, atol=AGREEMENT)


@pytest.mark.parametrize("kind", ["state-feedback", "modal"])
def test_our_controller_on_a_mujoco_plant_agrees_to_the_integration_error(kind):
    pytest.importorskip("mujoco")
    case = Case("arm7", **SCHEDULED_CASE)
    ours = case.ours(0.4, kind).joint("q")
    theirs = controlled_mujoco_loop(case, 0.4, kind)
    # MuJoCo's RK4 on the links, the motors by semi-implicit Euler at 10 kHz: it agrees to
    # that integration error (8e-5 rad measured on a 0.09 rad move), not to rounding
    err = np.max(np.abs(theirs - ours))
    assert np.ptp(ours) > 0.05 and err < 2e-3 * np.ptp(ours), err


def test_the_benchmark_checks_agreement_before_it_reports_times():
    pytest.importorskip("pinocchio")
    pytest.importorskip("mujoco")
    case = Case("planar_2r", **SCHEDULED_CASE)
    res = scheduled(case, "modal", 0.05, 1, time.process_time)
    assert res["ok"] and res["completed"] and res["pinocchio_agreement_q"] < AGREEMENT
    for side in ("pinocchio", "mujoco"):
        assert res[f"{side}_loop_s_per_sim_s"] > 0 and res[f"ratio_{side}_over_ours"] > 0


def test_the_controller_object_gives_the_logged_torque_and_checks_its_inputs():
    case = Case("planar_2r")
    r = case.ours(0.01, "modal")
    ctrl = case.controller("modal")
    assert ctrl.n == 2
    for k in (0, 5):  # the logged state at a control instant gives the logged torque
        x = {s: np.array([r[f"{s}_1"][k], r[f"{s}_2"][k]]) for s in
             ("theta", "q", "sigma", "dtheta", "dq")}
        tau = ctrl.step(float(r["t"][k]), x["theta"], x["q"], x["sigma"], x["dtheta"], x["dq"])
        np.testing.assert_array_equal(tau, [r["tau_m_1"][k], r["tau_m_2"][k]])
    assert ctrl.sigma_d == pytest.approx(list(x["sigma"]))
    with pytest.raises(vs.ParameterError, match="theta has 3 values"):
        ctrl.step(0.0, np.zeros(3), x["q"], x["sigma"], x["dtheta"], x["dq"])
    with pytest.raises(vs.ParameterError, match="controller"):
        _core.RobotController(str(case.robot.urdf), [j._core for j in case.robot.joints],
                              [case.sigma] * 2, [0.0, 0.0], "lqr")
