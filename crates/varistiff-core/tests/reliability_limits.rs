//! Controller limits (docs/reliability.md): motor torque saturation, absence of windup,
//! behaviour at the mechanical deflection limit and the sigma set-point range.

use varistiff_core::catalog;
use varistiff_core::control::{
    ControllerConfig, GainScheduler, Gravity, MotorPd, StateFeedbackController, StiffnessMode,
};
use varistiff_core::{preset, Controller, Joint, Measurement, ReferenceSample, VsaError};

fn with_limit(joint: &Joint, tmax: f64) -> Joint {
    Joint::new(joint.element().clone(), *joint.inertias(), tmax).unwrap()
}

fn sfc(joint: &Joint, grav: Gravity, cfg: ControllerConfig) -> StateFeedbackController {
    StateFeedbackController::new(joint.clone(), grav, GainScheduler::default(), cfg).unwrap()
}

fn at_rest(q: f64, theta: f64, sigma: f64) -> Measurement {
    Measurement {
        theta,
        q,
        sigma,
        ..Default::default()
    }
}

#[test]
fn torque_command_is_clipped_to_the_motor_limit() {
    let grav = Gravity::new(1.0).unwrap();
    for base in [
        catalog::vs_joint().unwrap(),
        catalog::qa_joint().unwrap(),
        catalog::sea().unwrap(),
    ] {
        let tmax = 5.0;
        let joint = with_limit(&base, tmax);
        let el = joint.element();
        let sigma = el.sigma_from_fraction(1.0).unwrap();
        let cfg = ControllerConfig::fixed_preset(sigma);
        // Unlimited twin: the raw command of the same law.
        let mut raw = sfc(&with_limit(&base, f64::INFINITY), grav, cfg);
        let mut c = sfc(&joint, grav, cfg);
        let mut pd = MotorPd::new(joint.clone(), grav, 2000.0, 50.0, sigma).unwrap();
        let mut pd_raw =
            MotorPd::new(with_limit(&base, f64::INFINITY), grav, 2000.0, 50.0, sigma).unwrap();
        for (q_d, expect_sat) in [(0.8, true), (-0.8, true), (1e-4, false)] {
            let r = ReferenceSample {
                q: q_d,
                ..Default::default()
            };
            let m = at_rest(0.0, 0.0, sigma);
            let (u, u_raw) = (c.step(&m, &r).unwrap(), raw.step(&m, &r).unwrap());
            let (p, p_raw) = (pd.step(&m, &r).unwrap(), pd_raw.step(&m, &r).unwrap());
            for (got, want) in [
                (u.tau_theta, u_raw.tau_theta),
                (p.tau_theta, p_raw.tau_theta),
            ] {
                assert!(got.abs() <= tmax);
                if expect_sat {
                    assert!(want.abs() > tmax, "raw {want} should saturate");
                    assert_eq!(got, tmax.copysign(want));
                } else {
                    assert!(want.abs() < tmax);
                    assert_eq!(got, want);
                }
            }
        }
    }
}

/// There is no integrator: after a long saturated phase the command equals that of a
/// fresh controller at the same measurement (nothing wound up).
#[test]
fn no_windup_after_long_saturation() {
    let joint = with_limit(&catalog::vs_joint().unwrap(), 3.0);
    let grav = Gravity::new(1.0).unwrap();
    let sigma = joint.element().sigma_from_fraction(0.5).unwrap();
    let cfg = ControllerConfig::fixed_preset(sigma);
    let mut c = sfc(&joint, grav, cfg);
    let mut pd = MotorPd::new(joint.clone(), grav, 2000.0, 50.0, sigma).unwrap();
    let far = ReferenceSample {
        q: 1.0,
        ..Default::default()
    };
    for _ in 0..5000 {
        assert_eq!(
            c.step(&at_rest(0.0, 0.0, sigma), &far).unwrap().tau_theta,
            3.0
        );
        assert_eq!(
            pd.step(&at_rest(0.0, 0.0, sigma), &far).unwrap().tau_theta,
            3.0
        );
    }
    let near = ReferenceSample {
        q: 0.01,
        ..Default::default()
    };
    let m = at_rest(0.0, 0.0, sigma);
    let after = c.step(&m, &near).unwrap().tau_theta;
    let fresh = sfc(&joint, grav, cfg).step(&m, &near).unwrap().tau_theta;
    assert!(after.abs() < 3.0, "still saturated: {after}");
    assert_eq!(after, fresh);
    let pd_fresh = MotorPd::new(joint.clone(), grav, 2000.0, 50.0, sigma)
        .unwrap()
        .step(&m, &near)
        .unwrap()
        .tau_theta;
    assert_eq!(pd.step(&m, &near).unwrap().tau_theta, pd_fresh);
}

/// A preset request at (and beyond) the torque the spring carries at its deflection limit:
/// phi_d stays inside [-phi_max, phi_max]; beyond it the step is a typed error.
#[test]
fn phi_d_stays_inside_the_deflection_limit() {
    let grav = Gravity::none();
    for joint in [
        catalog::vs_joint().unwrap(),
        catalog::qa_joint().unwrap(),
        catalog::sea().unwrap(),
        catalog::qbmove().unwrap(),
        catalog::bavs().unwrap(),
    ] {
        let el = joint.element();
        let sigma = el.sigma_from_fraction(0.5).unwrap();
        let pm = el.phi_max(sigma);
        let (_, t_hi) = preset::torque_range_at_sigma(el, sigma).unwrap();
        let jq = joint.inertias().j_q;
        let c = sfc(&joint, grav, ControllerConfig::fixed_preset(sigma));
        for frac in [0.5, 0.99, 1.0] {
            // tau_d = J_q qddot_d (13) without gravity.
            let r = ReferenceSample {
                ddq: frac * t_hi / jq,
                ..Default::default()
            };
            let (nom, _) = c.nominal(&at_rest(0.0, 0.0, sigma), &r).unwrap();
            assert!(nom.phi_d.abs() <= pm, "{}: phi_d {}", el.kind(), nom.phi_d);
            assert!(nom.phi_d > 0.0 && nom.theta_d.is_finite() && nom.tau_ff.is_finite());
        }
        let r = ReferenceSample {
            ddq: 1.01 * t_hi / jq,
            ..Default::default()
        };
        let mut c = c;
        assert!(matches!(
            c.step(&at_rest(0.0, 0.0, sigma), &r),
            Err(VsaError::InfeasibleTorque { .. })
        ));
    }
}

/// A measured deflection beyond the mechanical limit (sensor glitch, overload) gives a
/// finite command: the torque estimate saturates at the limit. For the VS-Joint the cam
/// profile itself is undefined beyond |phi| = rho / radius, where eval returns NaN.
#[test]
fn measured_deflection_beyond_the_limit_gives_no_nan() {
    let grav = Gravity::new(1.0).unwrap();
    let joint = catalog::vs_joint().unwrap();
    let el = joint.element();
    let sigma = el.sigma_from_fraction(1.0).unwrap();
    assert!(el.eval(0.5, sigma).tau.is_nan(), "cam domain assumption");
    let mut c = sfc(&joint, grav, ControllerConfig::fixed_preset(sigma));
    let r = ReferenceSample::default();
    let pm = el.phi_max(sigma);
    for phi in [0.25, 0.5, 3.0, -0.5] {
        let m = Measurement {
            theta: phi,
            dtheta: 0.3,
            q: 0.0,
            dq: 0.0,
            sigma,
            ..Default::default()
        };
        let cmd = c.step(&m, &r).unwrap();
        assert!(cmd.tau_theta.is_finite(), "phi {phi}: {cmd:?}");
        assert!(cmd.tau_theta.abs() <= joint.tau_theta_max());
    }
    // Beyond the limit at rest, the torque estimate is the one at the limit: the command
    // differs from the at-limit one only by the motor position term kp (phi - phi_max).
    // (Unlimited motor, so that the comparison is not hidden by the saturation.)
    let mut c = sfc(
        &with_limit(&joint, f64::INFINITY),
        grav,
        ControllerConfig::fixed_preset(sigma),
    );
    let at_limit = c.step(&at_rest(0.0, pm, sigma), &r).unwrap().tau_theta;
    let beyond = c.step(&at_rest(0.0, pm + 0.01, sigma), &r).unwrap();
    let want = at_limit - beyond.gains.kp * 0.01;
    assert!(
        (beyond.tau_theta - want).abs() <= 1e-9 * want.abs().max(1.0),
        "{} vs {want}",
        beyond.tau_theta
    );
}

/// sigma_d is always inside the adjuster range: a fixed preset outside it is rejected at
/// construction, a measured sigma outside it is clamped for the estimate, the stiffness
/// mode's sigma_d lies inside the range over the whole feasible torque interval.
#[test]
fn sigma_set_point_stays_in_range() {
    let grav = Gravity::none();
    for joint in [
        catalog::vs_joint().unwrap(),
        catalog::qa_joint().unwrap(),
        catalog::qbmove().unwrap(),
        catalog::bavs().unwrap(),
    ] {
        let el = joint.element();
        let (lo, hi) = el.sigma_range();
        let err = StateFeedbackController::new(
            joint.clone(),
            grav,
            GainScheduler::default(),
            ControllerConfig::fixed_preset(hi + 1e-3),
        )
        .unwrap_err();
        assert_eq!(err.parameter(), "sigma");
        let k_soft = el.eval(0.0, el.sigma_from_fraction(0.0).unwrap()).k_phi;
        let k_stiff = el.eval(0.0, el.sigma_from_fraction(1.0).unwrap()).k_phi;
        let mut cfg = ControllerConfig::fixed_preset(lo);
        // A mechanical target beyond the range at every torque: clamped to the stiffest.
        cfg.stiffness = StiffnessMode::TotalStiffness {
            k_tot: 0.6 * k_stiff,
            mech_ratio: 2.0,
        };
        let mut c = sfc(&joint, grav, cfg);
        let jq = joint.inertias().j_q;
        let mut n_ok = 0;
        for i in -10..=10 {
            let r = ReferenceSample {
                ddq: i as f64 * 0.05 * k_soft * 0.1 / jq,
                ..Default::default()
            };
            for s_meas in [lo - 1.0, hi + 1.0, 0.5 * (lo + hi)] {
                match c.step(&at_rest(0.0, 0.0, s_meas), &r) {
                    Ok(cmd) => {
                        n_ok += 1;
                        assert!(cmd.sigma_d >= lo && cmd.sigma_d <= hi, "{cmd:?}");
                        assert!(cmd.tau_theta.is_finite());
                    }
                    Err(e) => assert!(
                        matches!(
                            e,
                            VsaError::InfeasibleTorque { .. }
                                | VsaError::InfeasibleStiffness { .. }
                        ),
                        "{e}"
                    ),
                }
            }
        }
        assert!(n_ok > 0, "{}: no feasible step", el.kind());
    }
}
