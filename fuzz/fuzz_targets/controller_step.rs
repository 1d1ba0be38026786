//! `StateFeedbackController::step` and `MotorPd::step` on a built-in joint with arbitrary
//! measurements, references and configuration: never a panic; an Ok command has a finite
//! torque inside the motor limit, sigma_d inside the range and finite references.
#![no_main]
use libfuzzer_sys::fuzz_target;
use varistiff_core::control::{
    ControllerConfig, FeedForward, GainBounds, GainScheduler, Gravity, GravityCompensation,
    MotorPd, ScheduleOn, StateFeedbackController, StiffnessMode,
};
use varistiff_core::{Controller, Measurement, ReferenceSample};
use varistiff_fuzz::{catalog_joint, lerp, Bytes};

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes::new(data);
    let joint = catalog_joint(b.u8());
    let el = joint.element().clone();
    let (lo, hi) = el.sigma_range();
    let sigma = lerp(lo, hi, b.unit());
    let Ok(grav) = Gravity::new(b.f64()) else {
        return;
    };
    let mode = b.u8();
    let mut cfg = ControllerConfig::fixed_preset(sigma);
    if mode & 1 != 0 {
        cfg.feed_forward = FeedForward::None;
    }
    if mode & 2 != 0 {
        cfg.gravity = GravityCompensation::Online;
    }
    if mode & 4 != 0 {
        cfg.schedule_on = ScheduleOn::Nominal;
    }
    if mode & 8 != 0 {
        cfg.stiffness = StiffnessMode::TotalStiffness {
            k_tot: b.f64(),
            mech_ratio: b.f64(),
        };
    }
    let tmax = joint.tau_theta_max();
    let mut c =
        match StateFeedbackController::new(joint.clone(), grav, GainScheduler::default(), cfg) {
            Ok(c) => Some(c),
            Err(_) => None,
        };
    let mut pd = MotorPd::new(joint, grav, 2000.0, 50.0, sigma).expect("valid PD");
    for _ in 0..3 {
        let m = b.f64s::<6>();
        let meas = Measurement {
            t: 0.0,
            theta: m[0],
            dtheta: m[1],
            q: m[2],
            dq: m[3],
            sigma: if m[4].is_finite() {
                sigma + 1e-3 * m[4]
            } else {
                m[4]
            },
            dsigma: m[5],
        };
        let r = b.f64s::<5>();
        let refr = ReferenceSample {
            q: r[0],
            dq: r[1],
            ddq: r[2],
            d3q: r[3],
            d4q: r[4],
        };
        if let Some(c) = c.as_mut() {
            if let Ok(cmd) = c.step(&meas, &refr) {
                assert!(
                    cmd.tau_theta.is_finite() && cmd.tau_theta.abs() <= tmax,
                    "{cmd:?}"
                );
                assert!(cmd.sigma_d >= lo && cmd.sigma_d <= hi, "{cmd:?}");
                assert!(cmd.theta_d.is_finite() && cmd.tau_d.is_finite(), "{cmd:?}");
                assert!(GainBounds::default().contains(&cmd.gains), "{cmd:?}");
            }
        }
        if let Ok(cmd) = pd.step(&meas, &refr) {
            assert!(
                cmd.tau_theta.is_finite() && cmd.tau_theta.abs() <= tmax,
                "{cmd:?}"
            );
        }
    }
});
