//! Detection and reactions in the simulation: a 20 N m, 20 ms impact on planar_2r at 1 kHz
//! is detected within 10 ms at the automatic threshold (sensor noise on), on the right
//! joint with the right sign; each reaction changes what it should.

use crate::observer_common;

use observer_common::*;
use varistiff_core::dynamics::{ModelKind, PlantParams};
use varistiff_core::observer::Reaction;
use varistiff_core::rigid::{gravity_torque, RigidBodyData};
use varistiff_core::robot::{simulate_robot, Robot, RobotData, RobotResult, RobotScenario};
use varistiff_core::sim::{Channels, ExternalTorque, Reference, SensorNoise, SimConfig};

fn noisy(duration: f64, seed: u64) -> SimConfig {
    let z = Channels {
        theta: 0.0,
        dtheta: 0.0,
        q: 0.0,
        dq: 0.0,
        sigma: 0.0,
        dsigma: 0.0,
    };
    SimConfig {
        noise: Some(SensorNoise {
            std: Channels {
                theta: 2e-5,
                q: 2e-5,
                dtheta: 1e-3,
                dq: 5e-3,
                ..z
            },
            quantization: Channels {
                q: 2.0 * std::f64::consts::PI / 2f64.powi(17),
                ..z
            },
            seed,
        }),
        ..SimConfig::with_duration(duration)
    }
}

fn moving(robot: &Robot, s: &[f64]) -> RobotScenario {
    let q0 = [0.3, -0.2];
    let mut scenario = rest(robot, &q0, s);
    scenario.references[0] = Reference::SmoothStep {
        q0: 0.3,
        q1: 0.8,
        t0: 0.0,
        duration: 0.6,
    };
    scenario
}

#[test]
fn a_20_nm_20_ms_impact_on_planar_2r_is_detected_within_10_ms() {
    let robot = robot("planar_2r");
    let s = sigma(&robot, 0.6);
    let mut scenario = moving(&robot, &s);
    let (t0, amp) = (0.3, -20.0);
    scenario.disturbances[1] = pulse(amp, t0, 0.02);
    let mut c = observed(&robot, &s, 50.0, 1.0, Reaction::None, 1000);
    let mut data = RobotData::new(&robot);
    let thresholds = c
        .calibrate(&robot, &mut data, &scenario, &noisy(0.6, 1))
        .unwrap()
        .to_vec();
    let out = simulate_robot(&robot, &mut data, &mut c, &scenario, &noisy(0.6, 2)).unwrap();
    assert!(out.error.is_none());
    let d = c.detection().expect("detected");
    let delay = d.t - t0;
    eprintln!("thresholds {thresholds:?}, delay {delay} s, {d:?}");
    assert!((0.0..=0.010).contains(&delay), "delay {delay}");
    assert_eq!(d.joint, 1);
    assert_eq!(d.sign, -1.0);
    // the threshold is above the noise: no detection in the calibration-like run before t0
    assert!(d.t >= t0);
}

/// planar_2r moving in a horizontal plane (no gravity).
fn horizontal(r: &Robot) -> Robot {
    let rigid = r.rigid().with_gravity([0.0; 3]);
    let joints = r
        .transmissions()
        .iter()
        .map(|p| p.joint().clone())
        .collect();
    Robot::new(rigid, joints, PlantParams::new(ModelKind::Reduced)).unwrap()
}

/// A move of joint 1 of planar_2r to `q1` (rad) through a stiff wall at 0.25 rad (the motor PD
/// keeps pushing past the wall).
fn wall_run(reaction: Reaction, gravity: bool, q1: f64) -> (RobotResult, Robot, Option<f64>) {
    let mut robot = robot("planar_2r");
    if !gravity {
        robot = horizontal(&robot);
    }
    let s = sigma(&robot, 1.0);
    let mut scenario = rest(&robot, &[0.0, 0.0], &s);
    scenario.references[0] = Reference::SmoothStep {
        q0: 0.0,
        q1,
        t0: 0.0,
        duration: 0.5,
    };
    scenario.disturbances[0] = ExternalTorque::Wall {
        q_wall: 0.25,
        stiffness: 5e3,
        damping: 20.0,
        blend: 1e-3,
        side: 1.0,
    };
    let mut c = observed(&robot, &s, 50.0, 3.0, reaction, 2000);
    let out = simulate_robot(
        &robot,
        &mut RobotData::new(&robot),
        &mut c,
        &scenario,
        &SimConfig::with_duration(1.5),
    )
    .unwrap();
    assert!(out.error.is_none(), "{:?}", out.error);
    (out, robot, c.detection().map(|d| d.t))
}

/// Peak |tau_1| from `after` (s) on.
fn peak_after(out: &RobotResult, after: f64) -> f64 {
    let t = out.signal("t").unwrap();
    let tau = out.signal("tau_1").unwrap();
    t.iter()
        .zip(tau)
        .filter(|(t, _)| **t >= after)
        .fold(0.0f64, |m, (_, x)| m.max(x.abs()))
}

/// The contact transient before the detection is the same for every reaction. Once the
/// adjuster has moved, the soft preset carries far less torque for the motor PD's push into
/// the wall: the clamping torque, the peak spring torque over the last 0.5 s, drops. (The
/// peak right after the softening does not: the link rebounds off the wall and the soft
/// spring, with the motor held by its PD, reaches its deflection limit; docs/safety.md.)
#[test]
fn the_stiffness_reaction_lowers_the_peak_spring_torque() {
    let (none, _, t_none) = wall_run(Reaction::None, false, 0.35);
    let (soft, _, t_soft) = wall_run(Reaction::Stiffness, false, 0.35);
    assert!(t_none.is_some());
    assert_eq!(t_none, t_soft);
    let (a, b) = (peak_after(&none, 1.0), peak_after(&soft, 1.0));
    eprintln!("clamping spring torque (peak over t >= 1 s): none {a} N m, stiffness {b} N m");
    assert!(b < 0.5 * a, "{b} vs {a}");
    // and the softest preset is what the adjuster reached
    let sigma = *soft.signal("sigma_1").unwrap().last().unwrap();
    assert!((sigma - 0.002).abs() < 1e-6, "{sigma}");
}

#[test]
fn the_float_reaction_ends_with_the_motor_torque_at_gravity_only() {
    let (out, robot, t) = wall_run(Reaction::Float, true, 0.35);
    assert!(t.is_some());
    let n = robot.n();
    let last = out.len() - 1;
    let q: Vec<f64> = (1..=n)
        .map(|i| out.signal(&format!("q_{i}")).unwrap()[last])
        .collect();
    let mut g = vec![0.0; n];
    gravity_torque(
        robot.rigid(),
        &mut RigidBodyData::new(robot.rigid()),
        &q,
        &mut g,
    )
    .unwrap();
    let (none, _, _) = wall_run(Reaction::None, true, 0.35);
    for (i, &g_i) in g.iter().enumerate() {
        let tau_m = out.signal(&format!("tau_m_{}", i + 1)).unwrap()[last];
        assert!((tau_m - g_i).abs() < 1e-9, "joint {i}: {tau_m} vs g {g_i}");
        // the motor PD pushing into the wall is far from gravity only
        let pd = none.signal(&format!("tau_m_{}", i + 1)).unwrap()[last];
        if i == 0 {
            assert!((pd - g_i).abs() > 5.0, "{pd} vs {g_i}");
        }
    }
}

#[test]
fn the_retract_reaction_moves_away_from_the_wall() {
    let (none, _, _) = wall_run(Reaction::None, true, 0.35);
    let (back, _, t) = wall_run(Reaction::Retract { distance: 0.1 }, true, 0.35);
    assert!(t.is_some());
    let q_none = *none.signal("q_1").unwrap().last().unwrap();
    let q_back = *back.signal("q_1").unwrap().last().unwrap();
    eprintln!("final q_1: none {q_none}, retract {q_back}");
    // in contact (q near the wall at 0.25) without reaction; off the wall after retracting
    assert!(q_none > 0.245, "{q_none}");
    assert!(q_back < 0.2, "{q_back}");
}
