"""Torque from deflection: the error model of tau_hat, the dead zone, and the study."""

from __future__ import annotations

import numpy as np
import pytest
import varistiff as vs
from varistiff.identification.loops import loop_rate, simulate_loops
from varistiff.identification.torque_estimate import (
    deflection_error_std,
    estimate_errors,
    quantise,
    tau_hat,
)
from varistiff.identification.torque_study import study

J = vs.joint("vs_joint")
EL = J.element
SIG = EL.sigma_from_fraction(0.5)
PEAK = float(EL.torque(0.85 * EL.phi_limit(SIG), SIG))
V_S = 0.02 * 0.35 * EL.phi_limit(SIG) * loop_rate(J, SIG)


@pytest.fixture(scope="module")
def loops_no_friction():
    return simulate_loops(J, [SIG], v_s=V_S, positions=True)


@pytest.fixture(scope="module")
def loops_friction():
    return simulate_loops(J, [SIG], tau_f_phi=0.01 * PEAK, v_s=V_S, positions=True)


def test_tau_hat_is_the_element_torque_clamped_like_the_controller():
    lim = EL.phi_limit(SIG)
    assert tau_hat(EL, 0.3 * lim, SIG) == EL.torque(0.3 * lim, SIG)
    assert tau_hat(EL, 2.0 * lim, SIG) == EL.torque(lim, SIG)
    lo, hi = EL.sigma_range
    assert tau_hat(EL, 0.1, hi + 1.0) == EL.torque(0.1, hi)


def test_quantised_two_encoder_deflection_error_matches_the_model():
    rng = np.random.default_rng(3)
    step = 2 * np.pi / 2**14
    th, q = rng.uniform(0, 1, 200_000), rng.uniform(0, 1, 200_000)
    e = (quantise(th, step) - quantise(q, step)) - (th - q)
    assert np.std(e) == pytest.approx(deflection_error_std(step, 0.0), rel=0.01)


@pytest.mark.parametrize("bits", [12, 14, 17])
def test_estimate_error_follows_k_phi_times_deflection_error(loops_no_friction, bits):
    e = estimate_errors(EL, loops_no_friction, 2 * np.pi / 2**bits)
    assert e["estimate_rms"] == pytest.approx(e["predicted_rms"], rel=0.05)


def test_friction_is_a_dead_zone_that_resolution_does_not_remove(loops_friction):
    tau_f = 0.01 * PEAK
    for bits in (14, 17, 20):
        e = estimate_errors(EL, loops_friction, 2 * np.pi / 2**bits)
        assert e["estimate_rms"] == pytest.approx(e["predicted_rms"], rel=0.05)
        # the slow loops are almost always past the smoothing velocity: error ~ tau_f
        assert 0.9 * tau_f < e["estimate_rms"] < 1.1 * tau_f
    fine = estimate_errors(EL, loops_friction, 2 * np.pi / 2**20)
    assert fine["estimate_max"] < 1.05 * tau_f + 0.01 * tau_f
    comp = estimate_errors(EL, loops_friction, 2 * np.pi / 2**20,
                           friction={"tau_f_phi": tau_f, "d_phi": 0.0, "v_s": V_S})
    assert comp["compensated_rms"] < 0.05 * tau_f


def test_study_with_identified_element():
    d = study(frictions=(0.0, 0.01), encoder_bits=(14, 20))
    assert len(d) == 4
    clean = d[d.tau_f_fraction == 0.0]
    # high compliance, no friction: a 20-bit deflection beats a 0.1 %-noise torque sensor
    assert float(clean[clean.encoder_bits == 20].estimate_rms.iloc[0]) < 0.2 * float(
        clean.sensor_rms.iloc[0])
    fr = d[d.tau_f_fraction == 0.01]
    assert np.allclose(fr.tau_f_identified, fr.tau_f, rtol=0.10)
    assert np.all(fr.estimate_rms > 0.9 * fr.tau_f)


def test_result_tau_hat_is_the_identified_element_torque():
    from varistiff.identification import identify

    rng = np.random.default_rng(0)
    phi = rng.uniform(-0.1, 0.1, 200)
    res = identify({"phi": phi, "sigma": 0 * phi, "tau": 250.0 * phi}, element="linear")
    assert np.allclose(res.tau_hat(phi, 0.0), res.element.torque(phi, 0.0))
    assert res.tau_hat(0.05, 0.0) == pytest.approx(12.5, rel=1e-9)


def test_closed_loop_with_identified_model_matches_true_model_under_friction_and_quantisation():
    from varistiff.identification import identify
    from varistiff.identification.torque_study import closed_loop_study

    sig = [EL.sigma_from_fraction(f) for f in (0.2, 0.5, 0.9)]
    bench = simulate_loops(J, sig, tau_f_phi=0.005 * PEAK, v_s=V_S, noise=0.001 * PEAK,
                           every=20)
    ident = identify(bench, element="cam_roller", v_s=V_S, n_knots=8).joint("vs_joint")
    d = closed_loop_study(J, ident, frictions=(0.0, 0.01), encoder_bits=(0, 14))
    # torque from the identified deflection model: the link moves as with the true model
    assert np.all(d.max_q_difference < 1e-3 * 0.3)
    assert np.allclose(d.rms_identified, d.rms_true_model, rtol=0.05)
    # friction in the compliance leaves a positioning error (the paper's "uncertainty in
    # the positioning of the link for a given motor position"), growing with tau_f
    fr = d[d.encoder_bits == 0].set_index("tau_f_fraction")
    assert fr.final_true_model[0.01] > 10 * fr.final_true_model[0.0]
