//! Gain bounds of the modal design in joint-equivalent units (docs/control.md, Sec. 8):
//! mode i is scheduled as the single joint scaled to the inertia m_i = 1 / [T' T]_ii, so a
//! bound means per mode what it means per joint, and the one-link robot under any bounds
//! is the single joint under the same bounds.

use super::fixtures::{lcg, robot};
use super::*;
use super::{assert_close, config, pair};
use crate::catalog;
use crate::control::{
    design_gains, ControllerConfig, GainBounds, GainScheduler, Gravity as CtrlGravity, LinearPlant,
    PoleTargets, StateFeedbackController,
};
use crate::dynamics::{ModelKind, State};
use crate::sim::{simulate, ExternalTorque, PulseShape, Reference, Scenario};
use crate::{Gains, VsaError};
use proptest::prelude::*;

/// The single joint's sign bounds with finite upper bounds on kp and kd.
fn capped(kp_max: f64, kd_max: f64) -> GainBounds {
    let d = GainBounds::default();
    let mut hi = d.max();
    hi.kp = kp_max;
    hi.kd = kd_max;
    GainBounds::new(d.min(), hi).unwrap()
}

/// Holding under an impact with a kp bound that binds: the one-link modal controller is the
/// single joint's controller with the same bounds to 1e-12.
#[test]
fn one_link_modal_design_under_bounds_is_the_single_joint() {
    let (m, l) = (1.5, 0.25);
    let joint = catalog::vs_joint().unwrap();
    let (plant, robot) = pair(ModelKind::Reduced, &joint, m, l);
    let sigma = joint.element().sigma_from_fraction(0.6).unwrap();
    let k = joint.element().eval(0.0, sigma).k_phi;
    let lin = LinearPlant::new(
        joint.inertias().j_theta,
        joint.inertias().j_q,
        k,
        m * 9.81 * l,
    )
    .unwrap();
    let free = design_gains(&lin, &PoleTargets::default()).unwrap();
    let bounds = capped(0.5 * free.kp, f64::INFINITY);
    let scheduler = GainScheduler::new(bounds, PoleTargets::default(), 40).unwrap();
    let pulse = ExternalTorque::Pulse {
        amplitude: 4.0,
        t0: 0.1,
        duration: 0.01,
        shape: PulseShape::Smooth,
    };
    let scen = Scenario {
        initial: State::at_rest(0.0, 0.0, sigma),
        reference: Reference::Hold { q: 0.0 },
        disturbance: pulse,
    };
    let mut single_ctrl = StateFeedbackController::new(
        joint.clone(),
        CtrlGravity::new(m * 9.81 * l).unwrap(),
        scheduler.clone(),
        ControllerConfig::fixed_preset(sigma),
    )
    .unwrap();
    let single = simulate(&plant, &mut single_ctrl, &scen, &config(1.0)).unwrap();
    assert!(single.completed(), "{:?}", single.error);
    let mut ctrl = RobotStateFeedback::new(
        &robot,
        scheduler,
        RobotGainPolicy::Scheduled,
        RobotFeedbackConfig {
            structure: GainStructure::Modal,
            ..RobotFeedbackConfig::default()
        },
        &[sigma],
    )
    .unwrap();
    let mut rscen = RobotScenario::hold(&[0.0], &[sigma]);
    rscen.disturbances[0] = pulse;
    let mut data = RobotData::new(&robot);
    let multi = simulate_robot(&robot, &mut data, &mut ctrl, &rscen, &config(1.0)).unwrap();
    assert!(multi.completed(), "{:?}", multi.error);
    for (s, r, tol) in [
        ("q", "q_1", 1e-12),
        ("theta", "theta_1", 1e-12),
        ("tau_m", "tau_m_1", 1e-10),
    ] {
        assert_close(s, single.signal(s).unwrap(), multi.signal(r).unwrap(), tol);
    }
    // the bound binds, in joint units: the design moved inside it
    assert!(ctrl.bounds_active()[0]);
    let kp = ctrl.gains()[0].kp;
    assert!(
        kp <= 0.5 * free.kp * (1.0 + 1e-12) && kp >= 0.0,
        "{kp} vs {}",
        free.kp
    );
}

/// The modal design of `bounds` at rest at `q` (None where the springs cannot hold the arm).
fn modal_at(
    name: &str,
    qa: bool,
    load: f64,
    q: &[f64],
    preset: f64,
    bounds: GainBounds,
) -> Option<(RobotStateFeedback, CoupledLoop)> {
    let robot = robot(name, qa, load);
    let n = robot.n();
    let element = robot.transmissions()[0].joint().element();
    let sigma = vec![element.sigma_from_fraction(preset).unwrap(); n];
    let scheduler = GainScheduler::new(bounds, PoleTargets::default(), 40).unwrap();
    let config = RobotFeedbackConfig {
        structure: GainStructure::Modal,
        ..RobotFeedbackConfig::default()
    };
    let mut c = RobotStateFeedback::new(
        &robot,
        scheduler,
        RobotGainPolicy::Scheduled,
        config,
        &sigma,
    )
    .unwrap();
    match design_at(&mut c, &q[..n], &sigma) {
        Ok(lin) => Some((c, lin)),
        Err(VsaError::InfeasibleTorque { .. }) => None,
        Err(e) => panic!("{e}"),
    }
}

fn inside(g: &Gains, b: &GainBounds) -> bool {
    b.contains(g)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    /// Finite upper bounds in joint-equivalent units and the sign bounds: every mode's
    /// gains lie inside them at arbitrary configurations, presets and loads (the
    /// modal design's default has none, see `modal_scheduler`).
    #[test]
    fn modal_gains_stay_inside_joint_equivalent_bounds(
        q in proptest::collection::vec(-1.5f64..1.5, 7),
        preset in 0.1f64..1.0,
        load in 0.0f64..2.0,
        qa in any::<bool>(),
        kp_max in 5.0f64..500.0,
        kd_max in 1.0f64..50.0,
    ) {
        for name in ["planar_2r", "arm7"] {
            let b = capped(kp_max, kd_max);
            let Some((c, lin)) = modal_at(name, qa, load, &q, preset, b) else { continue };
            for (mode, g) in c.gains().iter().enumerate() {
                prop_assert!(inside(g, &b), "{name} mode {mode}: {g:?} outside {b:?}");
            }
            prop_assert!(lin.damping().unwrap().iter().all(|x| x.is_finite()));
        }
    }
}

/// The measurement behind the modal design's default (docs/control.md, Sec. 8): with the
/// single joint's sign bounds, a bound binds only in a few random cases (printed with the
/// worst damping then: on arm7 an unstable mode, -1); wherever none binds, every mode is at
/// 1/sqrt(2) as unbounded, so keeping the design unbounded changes nothing there.
#[test]
fn sign_bounds_bind_rarely_on_the_modal_design() {
    let mut rnd = lcg(11);
    for name in ["planar_2r", "arm7"] {
        let (mut cases, mut active, mut worst_active) = (0, 0, f64::INFINITY);
        for _ in 0..300 {
            let qa = rnd() < 0.5;
            let load = 2.0 * rnd();
            let q: Vec<f64> = (0..7).map(|_| 3.0 * rnd() - 1.5).collect();
            let preset = 0.1 + 0.9 * rnd();
            let Some((c, lin)) = modal_at(name, qa, load, &q, preset, GainBounds::default()) else {
                continue;
            };
            cases += 1;
            let xi = lin.damping().unwrap()[0];
            if c.bounds_active().iter().any(|a| *a) {
                active += 1;
                worst_active = worst_active.min(xi);
            } else {
                assert!((xi - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6, "{xi}");
            }
            for g in c.gains() {
                assert!(inside(g, &GainBounds::default()), "{g:?}");
            }
        }
        eprintln!("{name}: sign bounds active in {active} of {cases} cases, worst damping then {worst_active:.3}");
        assert!(
            cases > 100 && active * 20 < cases,
            "{name}: {active} of {cases}"
        );
    }
}
