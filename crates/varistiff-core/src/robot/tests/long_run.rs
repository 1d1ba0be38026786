//! The robot runner's long-run hooks and sensor: a cancelled run keeps its partial log and
//! stops after a bounded amount of work, progress counts every period, and a noisy sensor
//! on the one-link robot is the single joint's sensor.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use super::*;
use super::{assert_close, config, pair, two_link_robot};
use crate::catalog;
use crate::control::{Gravity as PdGravity, MotorPd};
use crate::dynamics::{Dissipation, ModelKind, State};
use crate::sim::{
    simulate, Channels, Reference, RunHooks, Scenario, SensorNoise, SimConfig, CHECK_EVERY_STEPS,
    CONTROL_STEP_WEIGHT,
};

fn noise() -> SensorNoise {
    SensorNoise {
        std: Channels {
            theta: 2e-4,
            dtheta: 5e-3,
            q: 1e-4,
            ..Channels::default()
        },
        quantization: Channels {
            theta: 1e-4,
            q: 2e-5,
            ..Channels::default()
        },
        seed: 11,
    }
}

#[test]
fn noisy_one_link_robot_is_the_noisy_single_joint() {
    let joint = catalog::qa_joint().unwrap();
    let (plant, robot) = pair(ModelKind::Full, &joint, 1.5, 0.25);
    let sigma = joint.element().sigma_from_fraction(0.5).unwrap();
    let reference = Reference::SmoothStep {
        q0: 0.0,
        q1: 0.3,
        t0: 0.05,
        duration: 0.2,
    };
    let cfg = SimConfig {
        noise: Some(noise()),
        ..config(0.5)
    };
    let scen = Scenario {
        initial: State::at_rest(0.0, 0.0, sigma),
        reference,
        disturbance: crate::sim::ExternalTorque::None,
    };
    let grav = PdGravity::new(1.5 * 9.81 * 0.25).unwrap();
    let mut pd = MotorPd::new(joint.clone(), grav, 600.0, 15.0, sigma).unwrap();
    let single = simulate(&plant, &mut pd, &scen, &cfg).unwrap();
    let mut rscen = RobotScenario::hold(&[0.0], &[sigma]);
    rscen.references[0] = reference;
    let mut data = RobotData::new(&robot);
    let mut rpd = RobotMotorPd::new(&robot, &[600.0], &[15.0], &[sigma]).unwrap();
    let multi = simulate_robot(&robot, &mut data, &mut rpd, &rscen, &cfg).unwrap();
    assert!(multi.completed(), "{:?}", multi.error);
    for (s, r) in [("q", "q_1"), ("theta", "theta_1"), ("tau_m", "tau_m_1")] {
        assert_close(
            s,
            single.signal(s).unwrap(),
            multi.signal(r).unwrap(),
            1e-12,
        );
    }
    // and the noise is really there: a noiseless run differs
    let clean = simulate_robot(&robot, &mut data, &mut rpd, &rscen, &config(0.5)).unwrap();
    let d = clean
        .signal("tau_m_1")
        .unwrap()
        .iter()
        .zip(multi.signal("tau_m_1").unwrap())
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(d > 1e-3, "noise changed tau_m by only {d}");
}

#[test]
fn noise_is_seeded_per_run_on_a_two_link_robot() {
    let robot = two_link_robot(ModelKind::Reduced, Dissipation::default());
    let sigma: Vec<f64> = robot
        .transmissions()
        .iter()
        .map(|p| p.joint().element().sigma_stiffest())
        .collect();
    let scen = RobotScenario::hold(&[0.0, 0.0], &sigma);
    let cfg = SimConfig {
        noise: Some(noise()),
        ..config(0.2)
    };
    let mut data = RobotData::new(&robot);
    let mut pd = RobotMotorPd::new(&robot, &[500.0, 300.0], &[10.0, 8.0], &sigma).unwrap();
    let a = simulate_robot(&robot, &mut data, &mut pd, &scen, &cfg).unwrap();
    let b = simulate_robot(&robot, &mut data, &mut pd, &scen, &cfg).unwrap();
    assert_eq!(a, b, "the same seed gives the same run");
    let other = SimConfig {
        noise: Some(SensorNoise {
            seed: 12,
            ..noise()
        }),
        ..cfg
    };
    let c = simulate_robot(&robot, &mut data, &mut pd, &scen, &other).unwrap();
    assert_ne!(a.signal("tau_m_2"), c.signal("tau_m_2"));
}

#[test]
fn progress_counts_every_period_and_a_cancelled_run_keeps_its_log() {
    let robot = two_link_robot(ModelKind::Full, Dissipation::default());
    let sigma: Vec<f64> = robot
        .transmissions()
        .iter()
        .map(|p| p.joint().element().sigma_stiffest())
        .collect();
    let scen = RobotScenario::hold(&[0.1, -0.2], &sigma);
    let cfg = config(0.5);
    let (_, n_periods) = cfg.validate().unwrap();
    let mut data = RobotData::new(&robot);
    let mut pd = RobotMotorPd::new(&robot, &[500.0, 300.0], &[10.0, 8.0], &sigma).unwrap();

    let progress = AtomicUsize::new(0);
    let hooks = RunHooks {
        cancel: None,
        progress: Some(&progress),
    };
    let full = simulate_robot_with(&robot, &mut data, &mut pd, &scen, &cfg, &hooks).unwrap();
    assert!(full.completed() && !full.interrupted);
    assert_eq!(progress.load(Ordering::Relaxed), n_periods);
    let plain = simulate_robot(&robot, &mut data, &mut pd, &scen, &cfg).unwrap();
    assert_eq!(plain, full, "hooks do not change the run");

    // cancelled before the start: stops at the first look, within CHECK_EVERY_STEPS units
    let cancel = AtomicBool::new(true);
    let hooks = RunHooks {
        cancel: Some(&cancel),
        progress: None,
    };
    let cut = simulate_robot_with(&robot, &mut data, &mut pd, &scen, &cfg, &hooks).unwrap();
    assert!(cut.interrupted && cut.error.is_none());
    let n: i64 = 2;
    let (n_sub, _) = cfg.validate().unwrap();
    let per_period = (n * (n_sub as i64) + CONTROL_STEP_WEIGHT * n) as usize;
    let bound = CHECK_EVERY_STEPS as usize / per_period + 2;
    assert!(
        !cut.is_empty() && cut.len() <= bound,
        "{} samples",
        cut.len()
    );
    for name in ["q_1", "theta_2", "E_kin"] {
        let k = cut.len();
        assert_eq!(cut.signal(name).unwrap(), &full.signal(name).unwrap()[..k]);
    }
}
