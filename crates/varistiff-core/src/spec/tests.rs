use super::*;
use crate::catalog;

fn parse(json: &str) -> std::result::Result<SimSpec, String> {
    serde_json::from_str(json).map_err(|e| e.to_string())
}

#[test]
fn an_empty_spec_is_the_default() {
    assert_eq!(parse("{}").unwrap(), SimSpec::default());
}

#[test]
fn unknown_fields_are_errors_naming_the_field_and_the_valid_ones() {
    for (json, field) in [
        (r#"{"plnt": {}}"#, "plnt"),
        (r#"{"plant": {"modl": "full"}}"#, "modl"),
        (r#"{"controller": {"kpp": 1.0}}"#, "kpp"),
        (r#"{"config": {"dt": 1.0}}"#, "dt"),
        (
            r#"{"scenario": {"reference": {"kind": "step", "q2": 1.0}}}"#,
            "q2",
        ),
        (
            r#"{"scenario": {"disturbance": {"kind": "constant", "tau": 1.0, "t1": 0.0}}}"#,
            "t1",
        ),
        (
            r#"{"scenario": {"disturbance": {"kind": "none", "tau": 1.0}}}"#,
            "tau",
        ),
        (r#"{"scenario": {"initial": {"phi": 0.1}}}"#, "phi"),
        (
            r#"{"plant": {"adjuster": {"kind": "kinematic", "tau": 0.1}}}"#,
            "tau",
        ),
        (r#"{"plant": {"dissipation": {"d": 0.1}}}"#, "d"),
        (
            r#"{"plant": {"adjuster": {"kind": "ideal", "kp": 0.1}}}"#,
            "kp",
        ),
        (r#"{"config": {"noise": {"theta": 0.1}}}"#, "theta"),
        (r#"{"controller": {"bounds": {"lo": null}}}"#, "lo"),
    ] {
        let e = parse(json).unwrap_err();
        assert!(
            e.contains(&format!("unknown field `{field}`")),
            "{json}: {e}"
        );
        assert!(
            e.contains("expected") || e.contains("there are no fields"),
            "{json}: {e}"
        );
    }
    let e = parse(r#"{"controller": {"kind": "lqr"}}"#).unwrap_err();
    assert!(
        e.contains("unknown variant `lqr`") && e.contains("state-feedback"),
        "{e}"
    );
}

#[test]
fn defaults_follow_the_runtime_types() {
    let s = SimSpec::default();
    let c = s.config.to_config().unwrap();
    assert_eq!(c, SimConfig::default());
    let p = s.plant.to_params().unwrap();
    assert_eq!(p, crate::dynamics::PlantParams::new(Default::default()));
    assert_eq!(p.model, crate::dynamics::ModelKind::Full);
}

#[test]
fn every_field_reaches_the_runtime_types() {
    let s = parse(
        r#"{"scenario": {
            "reference": {"kind": "rect_velocity", "q0": 0.1, "velocity": 2.0, "t0": 0.2,
                          "duration": 0.7, "edge": 0.03},
            "disturbance": {"kind": "constant", "tau": 1.5, "t0": 0.25},
            "initial": {"theta": 0.1, "q": 0.2, "dtheta": 0.3, "dq": 0.4, "sigma": 0.5,
                        "dsigma": 0.6}}}"#,
    )
    .unwrap();
    let sc = s.scenario.to_scenario(9.0).unwrap();
    assert_eq!(
        sc.reference,
        crate::sim::Reference::VelocityProfile {
            q0: 0.1,
            velocity: 2.0,
            t0: 0.2,
            duration: 0.7,
            edge: 0.03
        }
    );
    assert_eq!(
        sc.disturbance,
        ExternalTorque::Constant { tau: 1.5, t0: 0.25 }
    );
    assert_eq!(sc.initial.to_array(), [0.1, 0.2, 0.5, 0.3, 0.4, 0.6]);
    let none = SimSpec::default().scenario.to_scenario(9.0).unwrap();
    assert_eq!(none.initial.sigma, 9.0);
}

#[test]
fn auto_gravity_compensation_is_online_only_with_a_total_stiffness() {
    let mut c = ControllerSpec::default();
    assert_eq!(c.gravity_compensation(), GravityCompensation::Desired);
    c.k_tot = Some(100.0);
    assert_eq!(c.gravity_compensation(), GravityCompensation::Online);
    c.gravity_compensation = GravityCompensationSpec::Desired;
    assert_eq!(c.gravity_compensation(), GravityCompensation::Desired);
}

#[test]
fn every_controller_kind_builds_and_bad_values_are_typed_errors() {
    let joint = catalog::vs_joint().unwrap();
    for kind in [
        ControllerKind::StateFeedback,
        ControllerKind::FixedGain,
        ControllerKind::Pd,
        ControllerKind::None,
    ] {
        let c = ControllerSpec {
            kind,
            ..ControllerSpec::default()
        };
        c.build(&joint, 1.0).unwrap();
    }
    let bad = ControllerSpec {
        delay_steps: 17,
        ..ControllerSpec::default()
    };
    assert!(matches!(
        bad.build(&joint, 0.0),
        Err(crate::VsaError::OutOfRange {
            name: "delay_steps",
            ..
        })
    ));
}

use crate::control::GravityCompensation;
use crate::sim::ExternalTorque;

#[test]
fn every_plant_and_settings_field_reaches_the_runtime_types() {
    let s = parse(
        r#"{"plant": {"model": "reduced", "gravity": {"mass": 1.0, "com": 0.2, "g": 9.0},
            "dissipation": {"d_phi": 0.1, "tau_f_phi": 0.2, "b_theta": 0.3, "fc_theta": 0.4,
                            "b_q": 0.5, "fc_q": 0.6, "b_sigma": 0.7, "v_s": 0.8},
            "adjuster": {"kind": "kinematic", "time_constant": 0.02, "rate_max": 3.0}},
            "config": {"duration": 0.5, "physics_dt": 2e-4, "control_dt": 2e-3,
                       "integrator": "semi-implicit", "log_every": 3,
                       "noise": {"theta_std": 1.0, "q_std": 2.0, "dtheta_std": 3.0,
                                 "dq_std": 4.0, "sigma_std": 5.0, "dsigma_std": 6.0,
                                 "theta_quant": 7.0, "q_quant": 8.0, "dtheta_quant": 9.0,
                                 "dq_quant": 10.0, "sigma_quant": 11.0, "dsigma_quant": 12.0,
                                 "seed": 13}}}"#,
    )
    .unwrap();
    let p = s.plant.to_params().unwrap();
    assert_eq!(p.model, crate::dynamics::ModelKind::Reduced);
    assert_eq!(p.gravity.scale(), 1.0 * 9.0 * 0.2);
    let d = p.dissipation;
    assert_eq!(
        [
            d.d_phi,
            d.tau_f_phi,
            d.b_theta,
            d.fc_theta,
            d.b_q,
            d.fc_q,
            d.b_sigma,
            d.v_s
        ],
        [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]
    );
    assert_eq!(
        p.adjuster,
        crate::dynamics::Adjuster::Kinematic {
            time_constant: 0.02,
            rate_max: 3.0
        }
    );
    let c = s.config.to_config().unwrap();
    assert_eq!(
        (c.duration, c.physics_dt, c.control_dt, c.log_every),
        (0.5, 2e-4, 2e-3, 3)
    );
    assert_eq!(c.integrator, crate::sim::Integrator::SemiImplicitEuler);
    let n = c.noise.unwrap();
    let (a, q) = (n.std, n.quantization);
    assert_eq!(
        [a.theta, a.q, a.dtheta, a.dq, a.sigma, a.dsigma],
        [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    );
    assert_eq!(
        [q.theta, q.q, q.dtheta, q.dq, q.sigma, q.dsigma],
        [7.0, 8.0, 9.0, 10.0, 11.0, 12.0]
    );
    assert_eq!(n.seed, 13);
}

/// A sampling-aware spec builds only with the control period, and then gives other gains
/// than the continuous one (the paper's joint at 50 Hz: w_ref T ~ 0.9 rad).
#[test]
fn sampling_aware_spec_needs_the_period_and_changes_the_design() {
    use crate::Controller;
    let joint = catalog::vs_joint().unwrap();
    let aware = ControllerSpec {
        kind: ControllerKind::StateFeedback,
        design: DesignSpec::Paper,
        sampling_aware: true,
        ..ControllerSpec::default()
    };
    assert!(matches!(
        aware.build(&joint, 1.0),
        Err(crate::VsaError::Invalid {
            name: "sampling_aware",
            ..
        })
    ));
    assert!(aware.build_at_period(&joint, 1.0, 0.0).is_err());
    let plain = ControllerSpec {
        sampling_aware: false,
        ..aware
    };
    let m = crate::Measurement {
        t: 0.0,
        theta: 0.01,
        q: 0.0,
        sigma: joint.element().sigma_stiffest(),
        dtheta: 0.0,
        dq: 0.0,
        dsigma: 0.0,
    };
    let r = crate::ReferenceSample::default();
    let tau = |spec: &ControllerSpec| {
        let mut c = spec.build_at_period(&joint, 1.0, 0.02).unwrap();
        c.step(&m, &r).unwrap().tau_theta
    };
    let (a, p) = (tau(&aware), tau(&plain));
    assert!(a.is_finite() && (a - p).abs() > 1e-6 * p.abs(), "{a} {p}");
    // a continuous spec is the same with or without the period
    let mut c = plain.build(&joint, 1.0).unwrap();
    assert_eq!(c.step(&m, &r).unwrap().tau_theta, p);
}

/// planar_2r with VS-Joints, reduced model, and its stiffest presets.
fn planar_2r() -> (crate::robot::Robot, Vec<f64>) {
    let path = format!(
        "{}/../../python/varistiff/data/robots/planar_2r.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    let rigid = crate::rigid::RigidBodyModel::from_urdf_file(path).unwrap();
    let joint = catalog::vs_joint().unwrap();
    let sigma = vec![joint.element().sigma_stiffest(); 2];
    let params = crate::dynamics::PlantParams::new(crate::dynamics::ModelKind::Reduced);
    (
        crate::robot::Robot::new(rigid, vec![joint; 2], params).unwrap(),
        sigma,
    )
}

#[test]
fn robot_controller_kinds_keep_their_names_and_an_unknown_one_lists_the_valid_ones() {
    for kind in RobotControllerKind::ALL {
        let name = serde_json::to_string(&kind).unwrap();
        let back: RobotControllerKind = serde_json::from_str(&name).unwrap();
        assert_eq!(back, kind);
        let run: RobotRunSpec =
            serde_json::from_str(&format!(r#"{{"controller": {name}}}"#)).unwrap();
        assert_eq!(run.controller, kind);
    }
    let names: Vec<String> = RobotControllerKind::ALL
        .iter()
        .map(|k| serde_json::to_string(k).unwrap().replace('"', ""))
        .collect();
    assert_eq!(
        names,
        ["state-feedback", "modal", "fixed-gain", "pd", "none"]
    );
    let err = serde_json::from_str::<RobotControllerSpec>(r#"{"kind": "fixed_gain"}"#)
        .unwrap_err()
        .to_string();
    for name in &names {
        assert!(err.contains(name.as_str()), "{err}");
    }
    assert!(serde_json::from_str::<RobotControllerSpec>(r#"{"kp2": [1.0]}"#).is_err());
    assert_eq!(
        serde_json::from_str::<RobotControllerSpec>("{}").unwrap(),
        RobotControllerSpec::default()
    );
    assert_eq!(
        RobotRunSpec::default().controller,
        RobotControllerSpec::default().kind
    );
}

/// "fixed-gain" holds the paper's decentralised gains designed at q_design, whatever the
/// design asked for; "state-feedback" designs them anew at another configuration (M(q)
/// and g(q) change along planar_2r's elbow).
#[test]
fn fixed_gain_holds_the_paper_gains_of_its_design_configuration() {
    let (robot, sigma) = planar_2r();
    let dt = 1e-3;
    let (q0, q1) = ([0.0, 0.0], [0.8, 1.2]);
    let spec = |kind| RobotControllerSpec {
        kind,
        design: DesignSpec::Robust,
        sampling_aware: false,
        ..RobotControllerSpec::default()
    };
    let paper = RobotControllerSpec {
        design: DesignSpec::Paper,
        ..spec(RobotControllerKind::StateFeedback)
    };
    let mut sf = paper.state_feedback(&robot, &sigma, &q0, dt).unwrap();
    crate::robot::design_at(&mut sf, &q0, &sigma).unwrap();
    let at_q0 = sf.gains().to_vec();
    crate::robot::design_at(&mut sf, &q1, &sigma).unwrap();
    assert_ne!(sf.gains(), &at_q0[..]);
    let mut fg = spec(RobotControllerKind::FixedGain)
        .state_feedback(&robot, &sigma, &q0, dt)
        .unwrap();
    crate::robot::design_at(&mut fg, &q1, &sigma).unwrap();
    assert_eq!(fg.gains(), &at_q0[..]);
    // the robust design is another design
    let mut robust = spec(RobotControllerKind::StateFeedback)
        .state_feedback(&robot, &sigma, &q0, dt)
        .unwrap();
    crate::robot::design_at(&mut robust, &q0, &sigma).unwrap();
    assert_ne!(robust.gains(), &at_q0[..]);
}

#[test]
fn robot_controller_spec_errors_name_the_field() {
    let (robot, sigma) = planar_2r();
    let q0 = [0.0; 2];
    let name = |spec: RobotControllerSpec| match spec.build(&robot, &sigma, &q0, 1e-3) {
        Err(crate::VsaError::Invalid { name, .. } | crate::VsaError::OutOfRange { name, .. }) => {
            name
        }
        Err(e) => panic!("{e}"),
        Ok(_) => "built",
    };
    let of = RobotControllerSpec::of_kind;
    let k_tot = Some(vec![50.0; 2]);
    let fixed = RobotControllerSpec {
        k_tot: k_tot.clone(),
        ..of(RobotControllerKind::FixedGain)
    };
    assert_eq!(name(fixed), "k_tot");
    let short = RobotControllerSpec {
        k_tot: Some(vec![50.0]),
        ..of(RobotControllerKind::Modal)
    };
    assert_eq!(name(short), "k_tot");
    let kp = RobotControllerSpec {
        kp: Some(vec![1.0; 3]),
        ..of(RobotControllerKind::Pd)
    };
    assert_eq!(name(kp), "kp");
    let late = RobotControllerSpec {
        delay_steps: 17,
        ..of(RobotControllerKind::Pd)
    };
    assert_eq!(name(late), "delay_steps");
    assert_eq!(name(of(RobotControllerKind::None)), "built");
    let pd = of(RobotControllerKind::Pd);
    assert!(pd.state_feedback(&robot, &sigma, &q0, 1e-3).is_err());
    let ok = RobotControllerSpec {
        k_tot,
        ..of(RobotControllerKind::StateFeedback)
    };
    assert_eq!(name(ok), "built");
}

/// The built controller's torques come `delay_steps` control steps late (zero before),
/// the other command fields on time; the undelayed PD holds the arm's gravity at rest.
#[test]
fn built_robot_controllers_carry_the_delay() {
    use crate::robot::{RobotCommand, RobotMeasurement};
    let (robot, sigma) = planar_2r();
    let q = [0.3, -0.4];
    let z = [0.0; 2];
    let reference = [0.3, -0.4].map(|q| crate::ReferenceSample {
        q,
        ..crate::ReferenceSample::default()
    });
    let meas = |t| RobotMeasurement {
        t,
        theta: &q,
        dtheta: &z,
        q: &q,
        dq: &z,
        sigma: &sigma,
    };
    let run = |delay_steps| {
        let spec = RobotControllerSpec {
            delay_steps,
            ..RobotControllerSpec::of_kind(RobotControllerKind::Pd)
        };
        let mut c = spec.build(&robot, &sigma, &q, 1e-3).unwrap();
        let mut cmd = RobotCommand::zeros(2);
        (0..4)
            .map(|k| {
                c.step(&meas(k as f64 * 1e-3), &reference, &mut cmd)
                    .unwrap();
                cmd.clone()
            })
            .collect::<Vec<_>>()
    };
    let (now, late) = (run(0), run(2));
    assert!(now[0].tau_theta.iter().any(|&t| t.abs() > 1e-3));
    assert_eq!(late[0].tau_theta, vec![0.0; 2]);
    assert_eq!(late[1].tau_theta, vec![0.0; 2]);
    assert_eq!(late[2].tau_theta, now[0].tau_theta);
    assert_eq!(late[0].theta_d, now[0].theta_d);
}
