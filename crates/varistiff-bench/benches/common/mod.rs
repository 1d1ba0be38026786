//! Fixtures shared by the bench targets: the catalog VS-Joint, the joint of `benchmarks/`,
//! the scheduled controller and one RK4 step.
#![allow(dead_code)] // each bench target uses a subset

use varistiff_core::catalog;
use varistiff_core::control::{
    ControllerConfig, GainBounds, GainScheduler, Gravity, PoleTargets, StateFeedbackController,
};
use varistiff_core::dynamics::{Inputs, Plant, State};
use varistiff_core::elastic::{CamProfile, CamRollerSpring};
use varistiff_core::sim::{Reference, Scenario};
use varistiff_core::{ElasticElement, Gains, Inertias, Joint};

/// The catalog VS-Joint and its stiffest preset sigma.
pub fn vs_joint() -> (Joint, f64) {
    let joint = catalog::vs_joint().expect("catalog joint");
    let sigma = joint.element().sigma_stiffest();
    (joint, sigma)
}

/// The joint and scheduler of `benchmarks/` (python/varistiff/bench/baselines.py): circular-groove
/// cam roller k_s = 60000 N/m, rho = 6 mm, R = 20 mm, sigma = 10 mm, J = 0.5 / 0.5 kg m^2,
/// both pole pairs at 0.9 sqrt(K/J_q) with damping 0.707 (a double pair), gain box of the
/// baselines.
pub fn bench_joint() -> (Joint, f64, GainScheduler) {
    let profile = CamProfile::circular_groove(0.006, 0.02).expect("profile");
    let el = CamRollerSpring::new(60_000.0, profile, 0.001, 0.02, 0.999 * 0.3).expect("element");
    let inertias = Inertias {
        j_theta: 0.5,
        j_q: 0.5,
        j_c: 0.0,
        j_r: 0.0,
        j_sigma: 0.0,
        gear_ratio: 100.0,
    };
    let joint = Joint::new(ElasticElement::CamRoller(el), inertias, f64::INFINITY).expect("joint");
    let bounds = GainBounds::new(
        Gains {
            kp: 0.0,
            kd: 0.0,
            kt: -0.9,
            ks: 0.0,
        },
        Gains {
            kp: 5000.0,
            kd: 200.0,
            kt: 20.0,
            ks: 2.0,
        },
    )
    .expect("bounds");
    let t = PoleTargets::new([0.707; 2], [0.9; 2]).expect("targets");
    (
        joint,
        0.01,
        GainScheduler::new(bounds, t, 40).expect("scheduler"),
    )
}

pub fn controller(joint: &Joint, sigma: f64) -> StateFeedbackController {
    StateFeedbackController::new(
        joint.clone(),
        Gravity::none(),
        GainScheduler::default(),
        ControllerConfig::fixed_preset(sigma),
    )
    .expect("controller")
}

pub fn rk4_step(plant: &Plant, s: &State, u: &Inputs, h: f64) -> varistiff_core::Result<State> {
    let y = s.to_array();
    let f = |y: &[f64; 6]| -> varistiff_core::Result<[f64; 6]> {
        Ok(plant.derivative(&State::from_array(y), u)?.to_array())
    };
    let add = |a: &[f64; 6], k: &[f64; 6], c: f64| {
        let mut o = *a;
        for i in 0..6 {
            o[i] += c * k[i];
        }
        o
    };
    let k1 = f(&y)?;
    let k2 = f(&add(&y, &k1, 0.5 * h))?;
    let k3 = f(&add(&y, &k2, 0.5 * h))?;
    let k4 = f(&add(&y, &k3, h))?;
    let mut o = y;
    for i in 0..6 {
        o[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    Ok(State::from_array(&o))
}

/// The scheduled controller of `bench_joint` at sigma = 10 mm.
pub fn bench_controller() -> StateFeedbackController {
    let (joint, sigma, sched) = bench_joint();
    StateFeedbackController::new(
        joint,
        Gravity::none(),
        sched,
        ControllerConfig::fixed_preset(sigma),
    )
    .expect("controller")
}

/// The `benchmarks/` step 0 -> 0.5 rad at 0.5 s, as a 0.25 us smooth step (no control
/// instant inside it), at rest, sigma = 10 mm.
pub fn bench_step() -> Scenario {
    Scenario {
        reference: Reference::SmoothStep {
            q0: 0.0,
            q1: 0.5,
            t0: 0.5 - 0.5e-6,
            duration: 0.25e-6,
        },
        ..Scenario::hold(0.0, 0.01)
    }
}
