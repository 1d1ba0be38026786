//! The robust design of controller (12) (issue 14, docs/control.md Sec. 9): the paper's
//! design is untouched by it, its closed loop with the integral action is stable with the
//! target damping at every preset, and its integrator does not wind up.

use nalgebra::Matrix5;
use varistiff_core::catalog;
use varistiff_core::control::robust::{
    RobustDesign, INTEGRAL_LIMIT, INTEGRAL_RATIO, ROBUST_RATIOS,
};
use varistiff_core::control::{
    ControllerConfig, DesignMode, GainBounds, GainScheduler, Gravity, LinearPlant, PoleTargets,
    StateFeedbackController,
};
use varistiff_core::spec::{ControllerSpec, DesignSpec};
use varistiff_core::{Controller, Gains, Measurement, ReferenceSample};

fn reference(t: f64) -> ReferenceSample {
    // a smooth move and rest: every term of (11), (13) in use
    let s = (t / 0.2).min(1.0);
    ReferenceSample {
        q: 0.1 * s * s * (3.0 - 2.0 * s),
        dq: if s < 1.0 {
            0.1 * 6.0 * s * (1.0 - s) / 0.2
        } else {
            0.0
        },
        ..ReferenceSample::default()
    }
}

fn measurement(k: usize, sigma: f64) -> Measurement {
    let t = k as f64 * 1e-3;
    let r = reference(t);
    Measurement {
        t,
        theta: r.q + 0.01 + 1e-3 * (k as f64 * 0.37).sin(),
        dtheta: r.dq + 0.05 * (k as f64 * 0.11).cos(),
        q: r.q - 2e-3 * (k as f64 * 0.05).sin(),
        dq: r.dq,
        sigma,
        dsigma: 0.0,
    }
}

#[test]
fn paper_design_is_the_controller_without_the_additions_bit_for_bit() {
    for name in ["vs_joint", "qa_joint"] {
        let joint = catalog::by_name(name).unwrap().unwrap();
        let el = joint.element();
        for frac in [0.1, 0.5, 1.0] {
            let sigma = el.sigma_from_fraction(frac).unwrap();
            let spec = ControllerSpec {
                sigma: Some(sigma),
                design: DesignSpec::Paper,
                ..ControllerSpec::default()
            };
            let mut built = spec.build(&joint, 1.0).unwrap();
            let mut plain = StateFeedbackController::new(
                joint.clone(),
                Gravity::new(1.0).unwrap(),
                GainScheduler::new(GainBounds::default(), PoleTargets::default(), 40).unwrap(),
                ControllerConfig::fixed_preset(sigma),
            )
            .unwrap();
            for k in 0..400 {
                let m = measurement(k, sigma);
                let r = reference(m.t);
                let a = built.step(&m, &r).unwrap();
                let b = plain.step(&m, &r).unwrap();
                assert_eq!(
                    a.tau_theta.to_bits(),
                    b.tau_theta.to_bits(),
                    "{name} {frac} {k}"
                );
                assert_eq!(a, b);
            }
            assert_eq!(plain.integral_torque(), 0.0);
        }
    }
}

/// Eigenvalues of the linearised closed loop (8)-(9) under (12) with the integral
/// `ki * integral of (q_d - q)`; states (theta, dtheta, q, dq, z).
fn closed_loop_eigenvalues(p: &LinearPlant, g: &Gains, ki: f64) -> Vec<nalgebra::Complex<f64>> {
    let (jt, jq, k, gm) = (p.j_theta(), p.j_q(), p.k_phi(), p.dg_dq());
    // u = -(kp + kt K) th - (kd + ks K) thd + kt K q + ks K qd + ki z  (docs/control.md Sec. 2)
    let a = Matrix5::new(
        0.0,
        1.0,
        0.0,
        0.0,
        0.0,
        (-(g.kp + g.kt * k) - k) / jt,
        -(g.kd + g.ks * k) / jt,
        (g.kt * k + k) / jt,
        g.ks * k / jt,
        ki / jt,
        0.0,
        0.0,
        0.0,
        1.0,
        0.0,
        k / jq,
        0.0,
        -(k + gm) / jq,
        0.0,
        0.0,
        0.0,
        0.0,
        -1.0,
        0.0,
        0.0,
    );
    a.complex_eigenvalues().iter().copied().collect()
}

#[test]
fn robust_design_is_stable_with_the_floor_and_the_integral_at_every_preset() {
    for name in ["vs_joint", "qa_joint", "sea", "bavs", "qbmove"] {
        let joint = catalog::by_name(name).unwrap().unwrap();
        let el = joint.element();
        let i = joint.inertias();
        let w_floor = (el.eval(0.0, el.sigma_stiffest()).k_phi / i.j_q).sqrt();
        let design = RobustDesign {
            w_floor,
            integral_ratio: INTEGRAL_RATIO,
        };
        let mut min = GainBounds::default().min();
        min.ks = f64::NEG_INFINITY;
        let bounds = GainBounds::new(min, GainBounds::default().max()).unwrap();
        for frac in [0.0, 0.1, 0.3, 0.5, 0.8, 1.0] {
            let sigma = el.sigma_from_fraction(frac).unwrap();
            let k = el.eval(0.0, sigma).k_phi;
            let plant = LinearPlant::new(i.j_theta, i.j_q, k, 0.9).unwrap();
            let base =
                PoleTargets::new([PoleTargets::default().xi()[0]; 2], ROBUST_RATIOS).unwrap();
            let targets = design.floored(&base, &plant);
            let mut s = GainScheduler::new(bounds, targets, 40).unwrap();
            let out = s.schedule(&plant).unwrap();
            let ki = design.integral_gain(&out.gains, &plant, &targets);
            assert!(ki > 0.0, "{name} {frac}");
            let ev = closed_loop_eigenvalues(&plant, &out.gains, ki);
            let slowest_re = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
            assert!(slowest_re < 0.0, "{name} {frac}: unstable {ev:?}");
            // the damping of (14) is met (zero cost: closed form or the zero-cost family)
            assert!(out.cost < 1e-12, "{name} {frac}: cost {}", out.cost);
            // in closed form, without the integral, the poles are the floored targets
            if out.mode == DesignMode::ClosedForm {
                let ev4 = closed_loop_eigenvalues(&plant, &out.gains, 0.0);
                let slowest = ev4
                    .iter()
                    .filter(|z| z.norm() > 1e-9)
                    .map(|z| z.norm())
                    .fold(f64::INFINITY, f64::min);
                let w = w_floor.max(plant.reference_frequency());
                assert!(slowest >= ROBUST_RATIOS[0] * w * 0.999, "{name} {frac}");
            }
        }
    }
}

fn integral_of(c: &varistiff_core::delay::Delayed<varistiff_core::spec::AnyController>) -> f64 {
    match c.inner() {
        varistiff_core::spec::AnyController::StateFeedback(s) => s.integral_torque(),
        _ => unreachable!(),
    }
}

/// The robust design with integral action on a qa_joint limited to `tmax`, at 50 % preset.
fn integrating_controller(
    tmax: f64,
) -> (
    varistiff_core::delay::Delayed<varistiff_core::spec::AnyController>,
    f64,
) {
    let qa = catalog::qa_joint().unwrap();
    let joint = varistiff_core::Joint::new(qa.element().clone(), *qa.inertias(), tmax).unwrap();
    let sigma = joint.element().sigma_from_fraction(0.5).unwrap();
    let spec = ControllerSpec {
        sigma: Some(sigma),
        integral_ratio: INTEGRAL_RATIO,
        ..ControllerSpec::default()
    };
    (spec.build(&joint, 0.0).unwrap(), sigma)
}

fn held(k: usize, q: f64, sigma: f64) -> Measurement {
    Measurement {
        t: k as f64 * 1e-3,
        theta: q,
        dtheta: 0.0,
        q,
        dq: 0.0,
        sigma,
        dsigma: 0.0,
    }
}

#[test]
fn the_integral_accumulates_the_link_error_and_does_not_wind_up_while_saturated() {
    let r = ReferenceSample {
        q: 0.5,
        ..ReferenceSample::default()
    };
    // unsaturated (a small error, a large limit): tau_i grows monotonically with the error
    let (mut c, sigma) = integrating_controller(1e4);
    let mut last = 0.0;
    for k in 0..200 {
        c.step(&held(k, 0.499, sigma), &r).unwrap();
        let it = integral_of(&c);
        assert!(it >= last, "{k}: {it} < {last}");
        last = it;
    }
    assert!(last > 0.0);
    // saturated (the link held far from q_d with a 2 N m motor): bounded, and frozen once the
    // command saturates in the direction of the error
    let (mut c, sigma) = integrating_controller(2.0);
    let mut saturated = 0;
    for k in 0..3000 {
        let cmd = c.step(&held(k, 0.0, sigma), &r).unwrap();
        if cmd.tau_theta.abs() >= 2.0 {
            saturated += 1;
        }
        assert!(integral_of(&c).abs() <= INTEGRAL_LIMIT * 2.0 + 1e-12);
    }
    assert!(saturated > 2900);
    assert!(
        integral_of(&c) < INTEGRAL_LIMIT * 2.0,
        "wound up to the clamp"
    );
    c.reset();
    assert_eq!(integral_of(&c), 0.0);
}
