//! Allocation-free proof of the hot paths: a counting global allocator (varistiff-test-support,
//! installed in this test binary only) counts the current thread's allocations in a region;
//! the control step, the gain scheduler (free and constrained, cold and warm), the element
//! evaluations and the deflection inverse must make none.

use varistiff_core::catalog;
use varistiff_core::control::{
    ControllerConfig, DesignMode, FeedForward, GainBounds, GainScheduler, Gravity,
    GravityCompensation, LinearPlant, MotorPd, PoleTargets, ScheduleOn, StateFeedbackController,
    StiffnessMode,
};
use varistiff_core::elastic::{CamProfile, CamRollerSpring};
use varistiff_core::ReferenceSample;
use varistiff_core::{preset, Controller, ElasticElement, Gains, Joint, Measurement};
use varistiff_test_support::counted;

/// The counter itself works: a `Vec` allocation is seen.
#[test]
fn the_counter_sees_allocations() {
    let (v, n) = counted(|| vec![1.0f64; 16]);
    assert_eq!(v.len(), 16);
    assert!(n >= 1, "counter missed a Vec allocation");
}

fn joints() -> Vec<Joint> {
    let mut out: Vec<Joint> = catalog::JOINT_NAMES
        .iter()
        .map(|n| catalog::by_name(n).unwrap().unwrap())
        .collect();
    // Cam-roller elements with the two other cam profiles (polynomial and spline).
    let inert = *out[0].inertias();
    let phi: Vec<f64> = (0..=10).map(|i| 0.025 * i as f64).collect();
    let f: Vec<f64> = phi
        .iter()
        .map(|p| 0.015 * p * p + 0.02 * p.powi(4))
        .collect();
    for profile in [
        CamProfile::polynomial([0.015, 0.02, 0.0, 0.0]).unwrap(),
        CamProfile::from_samples(&phi, &f).unwrap(),
    ] {
        let el = CamRollerSpring::new(100_000.0, profile, 0.002, 0.03, 0.2).unwrap();
        out.push(Joint::new(ElasticElement::CamRoller(el), inert, 100.0).unwrap());
    }
    out
}

#[test]
fn element_eval_and_deflection_inverse_allocate_nothing() {
    for joint in joints() {
        let el = joint.element();
        let (lo, hi) = el.sigma_range();
        let ((), n) = counted(|| {
            let mut acc = 0.0;
            for i in 0..=8 {
                let sigma = lo + (hi - lo) * i as f64 / 8.0;
                let m = el.phi_max(sigma);
                for j in -8..=8 {
                    let phi = m * j as f64 / 8.0;
                    let ev = el.eval(phi, sigma);
                    acc += ev.tau + ev.k_phi;
                    let ev = el.checked_eval(phi, sigma).unwrap();
                    acc += ev.potential;
                    // Round trip through the deflection inverse.
                    let p = preset::deflection_for_torque(el, ev.tau, sigma).unwrap();
                    acc += p;
                }
                // Errors are allocation-free too.
                assert!(preset::deflection_for_torque(el, 1e9, sigma).is_err());
                assert!(preset::deflection_for_torque(el, f64::NAN, sigma).is_err());
            }
            assert!(acc.is_finite());
        });
        assert_eq!(n, 0, "{}: {n} allocations", el.kind());
    }
}

fn tight_bounds() -> GainBounds {
    GainBounds::new(
        Gains {
            kp: 0.0,
            kd: 0.0,
            kt: -1.0,
            ks: 0.0,
        },
        Gains {
            kp: 50.0,
            kd: 2.0,
            kt: 3.0,
            ks: 0.01,
        },
    )
    .unwrap()
}

#[test]
fn gain_scheduler_allocates_nothing() {
    let mut modes = [false; 3];
    let mode_index = |m: DesignMode| match m {
        DesignMode::ClosedForm => 0,
        DesignMode::Family => 1,
        DesignMode::Optimised => 2,
    };
    let wide = GainBounds::new(
        Gains {
            kp: 0.0,
            kd: 0.0,
            kt: -1.0,
            ks: 0.0,
        },
        Gains {
            kp: 1e4,
            kd: 1e3,
            kt: 1e3,
            ks: 0.02,
        },
    )
    .unwrap();
    for bounds in [GainBounds::default(), wide, tight_bounds()] {
        for k in [5.0, 43.0, 270.0, 2000.0] {
            for dg in [0.0, 2.0, -1.0] {
                let plant = LinearPlant::new(0.5, 0.5, k, dg).unwrap();
                let mut s = GainScheduler::new(bounds, PoleTargets::default(), 40).unwrap();
                let (outs, n) = counted(|| {
                    // cold, then warm
                    let a = s.schedule(&plant).unwrap();
                    let b = s.schedule(&plant).unwrap();
                    s.reset();
                    let c = s.schedule_with_stiffness(&plant, 0.3 * k).unwrap();
                    let d = s.schedule_with_stiffness(&plant, 0.3 * k).unwrap();
                    [a, b, c, d]
                });
                assert_eq!(n, 0, "k {k} dg {dg}: {n} allocations");
                for o in outs {
                    modes[mode_index(o.mode)] = true;
                }
            }
        }
    }
    assert_eq!(modes, [true; 3], "not every design stage was exercised");
}

fn configs(joint: &Joint) -> Vec<ControllerConfig> {
    let el = joint.element();
    let sigma = el.sigma_from_fraction(0.7).unwrap();
    let k0 = el.eval(0.0, el.sigma_from_fraction(0.5).unwrap()).k_phi;
    let base = ControllerConfig::fixed_preset(sigma);
    let mut out = vec![base];
    let mut c = base;
    c.feed_forward = FeedForward::None;
    out.push(c);
    let mut c = base;
    c.gravity = GravityCompensation::Online;
    c.schedule_on = ScheduleOn::Nominal;
    out.push(c);
    if el.sigma_range().0 < el.sigma_range().1 {
        let mut c = base;
        c.stiffness = StiffnessMode::TotalStiffness {
            k_tot: 0.4 * k0,
            mech_ratio: 2.0,
        };
        out.push(c);
    }
    out
}

#[test]
fn controller_steps_allocate_nothing() {
    let grav = Gravity::new(1.0).unwrap();
    for joint in joints() {
        let el = joint.element();
        for bounds in [GainBounds::default(), tight_bounds()] {
            for cfg in configs(&joint) {
                let sched = GainScheduler::new(bounds, PoleTargets::default(), 40).unwrap();
                let mut c = StateFeedbackController::new(joint.clone(), grav, sched, cfg).unwrap();
                let sigma = el.sigma_from_fraction(0.7).unwrap();
                let mut err = None;
                let (results, n) = counted(|| {
                    let mut ok = 0usize;
                    for i in 0..20 {
                        let t = i as f64 * 1e-3;
                        let m = Measurement {
                            t,
                            theta: 0.05 * (7.0 * t).sin(),
                            dtheta: 0.1,
                            q: 0.02,
                            dq: -0.05,
                            sigma,
                            dsigma: 0.0,
                        };
                        let r = ReferenceSample {
                            q: 0.1,
                            dq: 0.2,
                            ddq: 0.5,
                            d3q: 1.0,
                            d4q: -2.0,
                        };
                        match c.step(&m, &r) {
                            Ok(_) => ok += 1,
                            Err(e) => err = Some(e),
                        }
                    }
                    // A failing step (bad measurement) allocates nothing either.
                    let bad = Measurement {
                        theta: f64::NAN,
                        ..Default::default()
                    };
                    assert!(c.step(&bad, &ReferenceSample::default()).is_err());
                    c.reset();
                    ok
                });
                assert_eq!(n, 0, "{} {cfg:?}: {n} allocations", el.kind());
                // The only admissible failure: (18) needs kp > 0, which a box with
                // kp_min = 0 may not deliver (typed error naming kp).
                if results < 20 {
                    let e = err.unwrap();
                    assert!(
                        cfg.feed_forward == FeedForward::None && e.parameter() == "kp",
                        "{} {cfg:?}: {e}",
                        el.kind()
                    );
                }
            }
        }
        let sigma = el.sigma_from_fraction(0.5).unwrap();
        let mut pd = MotorPd::new(joint.clone(), grav, 2000.0, 50.0, sigma).unwrap();
        let (ok, n) = counted(|| {
            let m = Measurement {
                theta: 0.01,
                dtheta: 0.1,
                q: 0.0,
                dq: 0.0,
                sigma,
                ..Default::default()
            };
            let r = ReferenceSample {
                q: 0.3,
                ..Default::default()
            };
            (0..20).all(|_| pd.step(&m, &r).is_ok())
        });
        assert_eq!(n, 0, "MotorPd on {}: {n} allocations", el.kind());
        assert!(ok);
    }
}

#[test]
fn preset_inverse_allocates_nothing() {
    for joint in joints() {
        let el = joint.element();
        let ((), n) = counted(|| {
            for tau in [-5.0, 0.0, 0.3, 7.0] {
                if let Ok((kmin, kmax)) = preset::stiffness_range_at_torque(el, tau) {
                    let _ = preset::solve_preset(el, tau, 0.5 * (kmin + kmax));
                }
            }
        });
        assert_eq!(n, 0, "{}: {n} allocations", el.kind());
    }
}
