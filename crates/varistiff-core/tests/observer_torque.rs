//! The observer's tau_J from a joint-torque sensor (issue 30 item 1, "a measured torque
//! where given") against tau_J from the measured deflection through the nominal element.
//! Core: the torque-fed step equals the deflection step when fed the element's torque at
//! the measured state, and a bad torque is a typed error. In the robot simulator: with an
//! exact model both give the same residual to rounding of the spring torque; with a 10 %
//! stiffer plant spring than the model's, the sensor's residual still tracks the lagged
//! tau_ext while the deflection's carries the element error.

use crate::observer_common;

use observer_common::*;
use varistiff_core::catalog;
use varistiff_core::dynamics::{Dissipation, Inputs, ModelKind, Plant, PlantParams, State};
use varistiff_core::elastic::{CamProfile, CamRollerSpring, ElasticElement};
use varistiff_core::error::VsaError;
use varistiff_core::joint::Joint;
use varistiff_core::observer::{MomentumObserver, Reaction, TorqueSource};
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::robot::{simulate_robot, Robot, RobotData, RobotMeasurement};
use varistiff_core::sim::{Reference, SimConfig};

/// planar_2r with VS-Joints whose cam spring rate is `scale` times the catalogue's.
fn planar_2r_scaled(scale: f64) -> Robot {
    let rigid = RigidBodyModel::from_urdf_file(urdf("planar_2r")).unwrap();
    let base = catalog::vs_joint().unwrap();
    let profile = CamProfile::circular_groove(0.010, 0.030).unwrap();
    let el = CamRollerSpring::new(100_000.0 * scale, profile, 0.002, 0.030, 0.2).unwrap();
    let joint = Joint::new(ElasticElement::CamRoller(el), *base.inertias(), 100.0)
        .unwrap()
        .with_speed_limits(base.dtheta_max(), base.dsigma_max())
        .unwrap();
    Robot::new(rigid, vec![joint; 2], PlantParams::new(ModelKind::Reduced)).unwrap()
}

/// Worst |r - lagged tau_ext| over the run (N m) and the residual log, observer on
/// `model`, plant `plant`, tau_J from `torque`.
fn run(model: &Robot, plant: &Robot, torque: TorqueSource) -> (f64, Vec<Vec<f64>>) {
    let n = model.n();
    let s = sigma(model, 1.0);
    let q0 = [0.4, 0.3];
    let mut scenario = rest(plant, &q0, &s);
    for (i, r) in scenario.references.iter_mut().enumerate() {
        *r = Reference::SmoothStep {
            q0: q0[i],
            q1: q0[i] - 0.3,
            t0: 0.05,
            duration: 0.6,
        };
    }
    let (a, t0, w, k) = (20.0, 0.2, 0.02, 50.0);
    scenario.disturbances[1] = pulse(a, t0, w);
    let config = SimConfig::with_duration(0.7);
    let mut c =
        observed(model, &s, k, f64::INFINITY, Reaction::None, 1000).with_torque_source(torque);
    let out = simulate_robot(
        plant,
        &mut RobotData::new(plant),
        &mut c,
        &scenario,
        &config,
    )
    .unwrap();
    assert!(out.error.is_none(), "{:?}", out.error);
    assert_eq!(out.end_stop_hits, 0);
    let log = c.log();
    let mut worst = 0.0f64;
    for (j, &t) in log.t.iter().enumerate() {
        for i in 0..n {
            let want = if i == 1 {
                lagged_pulse(a, t0, w, k, t)
            } else {
                0.0
            };
            worst = worst.max((log.r[i][j] - want).abs());
        }
    }
    (worst, log.r.clone())
}

#[test]
fn sensor_and_deflection_agree_on_the_exact_model() {
    let robot = robot("planar_2r");
    let (e_d, r_d) = run(&robot, &robot, TorqueSource::Deflection);
    let (e_s, r_s) = run(&robot, &robot, TorqueSource::Sensor);
    // the plant's joint torque is the element's (no damping, no stop engaged): the
    // residuals differ only by the rounding of tau_J, accumulated by the integral
    let diff = r_d
        .iter()
        .zip(&r_s)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    eprintln!("exact model: lag error deflection {e_d:.3e}, sensor {e_s:.3e}, diff {diff:.3e} N m");
    assert!(diff < 1e-9, "residuals differ by {diff:e} N m");
    assert!(e_s < 0.2, "sensor lag error {e_s} N m");
}

#[test]
fn sensor_tracks_the_external_torque_under_element_mismatch() {
    let model = robot("planar_2r");
    let plant = planar_2r_scaled(1.1);
    let (e_d, _) = run(&model, &plant, TorqueSource::Deflection);
    let (e_s, _) = run(&model, &plant, TorqueSource::Sensor);
    eprintln!(
        "10 % stiffer plant spring: worst |r - lagged tau_ext| deflection {e_d:.3} N m, \
         sensor {e_s:.3} N m, ratio {:.1}",
        e_d / e_s
    );
    // the sensor path keeps the exact model's 1 % of a 20 N m pulse
    assert!(e_s < 0.2, "sensor lag error {e_s} N m");
    assert!(e_d > 10.0 * e_s, "deflection {e_d} vs sensor {e_s} N m");
}

fn measurement<'a>(x: &'a [f64], t: f64) -> RobotMeasurement<'a> {
    let n = x.len() / 5;
    RobotMeasurement {
        t,
        theta: &x[..n],
        q: &x[n..2 * n],
        sigma: &x[2 * n..3 * n],
        dtheta: &x[3 * n..4 * n],
        dq: &x[4 * n..],
    }
}

#[test]
fn step_with_the_element_torque_equals_step() {
    let robot = robot("planar_2r");
    let s = sigma(&robot, 0.6);
    let mut a = MomentumObserver::new(&robot, &[40.0, 60.0]).unwrap();
    let mut b = a.clone();
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        let q = [0.3 * (3.0 * t).sin(), -0.2 + 0.5 * t];
        let phi = [0.05 * (7.0 * t).cos(), -0.03 * (5.0 * t).sin()];
        let x = [
            q[0] + phi[0],
            q[1] + phi[1],
            q[0],
            q[1],
            s[0],
            s[1],
            0.9 * (3.0 * t).cos() - 0.35 * (7.0 * t).sin(),
            0.5 - 0.15 * (5.0 * t).cos(),
            0.9 * (3.0 * t).cos(),
            0.5,
        ];
        let m = measurement(&x, t);
        let mut tau = [0.0; 2];
        for (i, p) in robot.transmissions().iter().enumerate() {
            let sp = p.spring(&State {
                theta: x[i],
                q: x[2 + i],
                sigma: x[4 + i],
                dtheta: x[6 + i],
                dq: x[8 + i],
                dsigma: 0.0,
            });
            tau[i] = sp.element.tau + sp.stop.tau;
        }
        let ra = a.step(&m).unwrap().to_vec();
        let rb = b.step_with_torque(&m, &tau).unwrap();
        assert_eq!(ra.as_slice(), rb, "step {k}");
        assert_eq!(a.spring_torque(), b.spring_torque());
    }
    assert!(a.residual().iter().any(|r| r.abs() > 1e-3));
}

#[test]
fn a_bad_measured_torque_is_a_typed_error() {
    let robot = robot("planar_2r");
    let mut o = MomentumObserver::new(&robot, &[50.0, 50.0]).unwrap();
    let x = [0.0; 10];
    let m = measurement(&x, 0.0);
    match o.step_with_torque(&m, &[1.0]) {
        Err(VsaError::Invalid { name, value, .. }) => {
            assert_eq!(name, "measured joint torque");
            assert_eq!(value, 1.0);
        }
        other => panic!("{other:?}"),
    }
    for bad in [f64::NAN, f64::INFINITY] {
        match o.step_with_torque(&m, &[0.0, bad]) {
            Err(VsaError::NonFinite { name, .. }) => assert_eq!(name, "measured joint torque"),
            other => panic!("{other:?}"),
        }
    }
    // the observer is still usable and starts at r = 0
    assert_eq!(o.step_with_torque(&m, &[0.0, 0.0]).unwrap(), &[0.0, 0.0]);
}

/// Spring damping and friction, motor friction, no link friction: the link-side force of
/// the plant is then its joint torque alone (tau_ext = 0).
fn spring_losses() -> Dissipation {
    Dissipation {
        d_phi: 0.4,
        tau_f_phi: 0.3,
        b_theta: 0.2,
        fc_theta: 0.5,
        v_s: 1e-3,
        ..Dissipation::default()
    }
}

#[test]
fn the_joint_torque_is_the_link_side_force_the_plant_applies() {
    // oracle: Plant::transmission's f_q = tau_ext - F_q + tau_defl with tau_ext = F_q = 0,
    // inside the deflection limit and in the end stop (|phi| > 0.2 rad), moving both ways
    let params = PlantParams {
        dissipation: spring_losses(),
        ..PlantParams::new(ModelKind::Full)
    };
    let plant = Plant::new(catalog::vs_joint().unwrap(), params).unwrap();
    let mut engaged = 0;
    for (phi, dphi) in [
        (0.05, 0.3),
        (-0.12, -2.0),
        (0.0, 0.0),
        (0.21, 0.5),
        (-0.23, 1.5),
    ] {
        let s = State {
            theta: 0.3 + phi,
            q: 0.3,
            sigma: 0.02,
            dtheta: 0.7 + dphi,
            dq: 0.7,
            dsigma: 0.0,
        };
        let inputs = Inputs {
            tau_theta: 3.0,
            sigma_d: s.sigma,
            tau_ext: 0.0,
        };
        let f_q = plant.transmission(&s, &inputs).unwrap().f_q;
        let tau = plant.joint_torque(&s);
        assert_eq!(tau.to_bits(), f_q.to_bits(), "phi {phi}, dphi {dphi}");
        let sp = plant.spring(&s);
        engaged += usize::from(sp.stop.engaged);
        if dphi != 0.0 {
            // the damping is in it: not the element and stop alone
            assert!(
                (tau - sp.element.tau - sp.stop.tau).abs() > 0.1,
                "phi {phi}"
            );
        }
    }
    assert_eq!(engaged, 2);
}

#[test]
fn the_sensor_reads_the_springs_damping_the_deflection_path_misses() {
    // the plant's spring has damping and friction the observer's (lossless) model lacks
    let model = robot("planar_2r");
    let rigid = RigidBodyModel::from_urdf_file(urdf("planar_2r")).unwrap();
    let params = PlantParams {
        dissipation: spring_losses(),
        ..PlantParams::new(ModelKind::Reduced)
    };
    let plant = Robot::new(rigid, vec![catalog::vs_joint().unwrap(); 2], params).unwrap();
    let (e_d, _) = run(&model, &plant, TorqueSource::Deflection);
    let (e_s, _) = run(&model, &plant, TorqueSource::Sensor);
    eprintln!(
        "spring damping 0.4 N m s/rad, friction 0.3 N m: deflection {e_d:.3}, sensor {e_s:.3} N m"
    );
    assert!(e_s < 0.2, "sensor lag error {e_s} N m");
    assert!(e_d > 5.0 * e_s, "deflection {e_d} vs sensor {e_s} N m");
}
