//! The observer of the C ABI: its residual equals the core's observed run bit for bit
//! (fed the run's logged states), it detects a pulse, and bad inputs give error codes:
//! NULL and destroyed handles, gain <= 0, a NaN threshold, wrong sizes.

use std::ptr::{null, null_mut};

use varistiff::error::VstStatus;
use varistiff::joint::*;
use varistiff::observer::*;
use varistiff::robot::*;
use varistiff_core::dynamics::{ModelKind, PlantParams};
use varistiff_core::observer::{ObservedController, ObserverSettings, Reaction};
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::robot::{simulate_robot, Robot, RobotData, RobotMotorPd, RobotScenario};
use varistiff_core::sim::{ExternalTorque, PulseShape, SimConfig};

use crate::common::PLANAR_2R as URDF;
const N: usize = 2;

unsafe fn make_robot() -> (*mut VstJoint, *mut VstRobot) {
    unsafe { crate::common::planar_2r_qa() }
}

fn core_robot() -> Robot {
    let rigid = RigidBodyModel::from_urdf_file(URDF).unwrap();
    let j = varistiff_core::catalog::qa_joint().unwrap();
    Robot::new(rigid, vec![j; N], PlantParams::new(ModelKind::Reduced)).unwrap()
}

#[test]
fn residual_equals_the_core_bit_for_bit_and_detects_a_pulse() {
    let robot = core_robot();
    let sigma = [0.1; N];
    let mut scenario = RobotScenario::hold(&[0.0; N], &sigma);
    scenario.disturbances[1] = ExternalTorque::Pulse {
        amplitude: 20.0,
        t0: 0.1,
        duration: 0.02,
        shape: PulseShape::Rectangular,
    };
    let pd = RobotMotorPd::new(&robot, &[2000.0; N], &[50.0; N], &sigma).unwrap();
    let settings = ObserverSettings {
        gain: vec![50.0; N],
        threshold: vec![2.0; N],
        band: None,
        reaction: Reaction::None,
    };
    let mut c = ObservedController::new(&robot, pd, &settings, 1000).unwrap();
    let config = SimConfig::with_duration(0.3);
    let out = simulate_robot(
        &robot,
        &mut RobotData::new(&robot),
        &mut c,
        &scenario,
        &config,
    )
    .unwrap();
    let sig = |name: &str, i: usize| out.signal(&format!("{name}_{}", i + 1)).unwrap().to_vec();
    let cols: Vec<[Vec<f64>; 5]> = (0..N)
        .map(|i| {
            [
                sig("theta", i),
                sig("dtheta", i),
                sig("q", i),
                sig("dq", i),
                sig("sigma", i),
            ]
        })
        .collect();
    unsafe {
        let (joint, vrobot) = make_robot();
        let mut obs = null_mut();
        let (gain, thr) = ([50.0; N], [2.0; N]);
        assert_eq!(
            vst_observer_create(vrobot, gain.as_ptr(), thr.as_ptr(), N, &mut obs),
            VstStatus::VST_OK
        );
        let t = out.signal("t").unwrap();
        let mut first = None;
        for (k, &tk) in t.iter().enumerate() {
            let row = |b: usize| -> [f64; N] { std::array::from_fn(|i| cols[i][b][k]) };
            let (th, dth, q, dq, s) = (row(0), row(1), row(2), row(3), row(4));
            let m = VstRobotMeasurement {
                struct_size: size_of::<VstRobotMeasurement>(),
                n: N,
                t: tk,
                theta: th.as_ptr(),
                dtheta: dth.as_ptr(),
                q: q.as_ptr(),
                dq: dq.as_ptr(),
                sigma: s.as_ptr(),
            };
            let mut r = [0.0; N];
            let mut det = 0;
            assert_eq!(
                vst_observer_step(obs, &m, r.as_mut_ptr(), N, &mut det),
                VstStatus::VST_OK
            );
            for (ri, col) in r.iter().zip(&c.log().r) {
                assert_eq!(ri.to_bits(), col[k].to_bits(), "step {k}");
            }
            if det == 1 && first.is_none() {
                first = Some(tk);
            }
        }
        let mut d = VstDetection {
            struct_size: size_of::<VstDetection>(),
            ..Default::default()
        };
        assert_eq!(vst_observer_detection(obs, &mut d), VstStatus::VST_OK);
        let core = c.detection().unwrap();
        assert_eq!(
            (d.detected, d.t, d.joint, d.sign),
            (1, core.t, core.joint, core.sign)
        );
        assert_eq!(first, Some(core.t));
        assert!(d.t > 0.1 && d.t < 0.11);
        // g(q) at the last measured q, the float reaction's motor torque: the core's
        let mut g = [0.0; N];
        assert_eq!(
            vst_observer_gravity(obs, g.as_mut_ptr(), N),
            VstStatus::VST_OK
        );
        for (a, b) in g.iter().zip(c.observer().gravity()) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert!(
            g.iter().any(|v| v.abs() > 1e-2),
            "the pulse swung the arm: {g:?}"
        );
        assert_eq!(
            vst_observer_gravity(obs, null_mut(), N),
            VstStatus::VST_ERR_NULL_POINTER
        );
        assert_eq!(
            vst_observer_gravity(obs, g.as_mut_ptr(), 1),
            VstStatus::VST_ERR_WRONG_SIZE
        );
        assert_eq!(
            vst_observer_gravity(null(), g.as_mut_ptr(), N),
            VstStatus::VST_ERR_NULL_POINTER
        );
        assert_eq!(vst_observer_reset(obs), VstStatus::VST_OK);
        assert_eq!(vst_observer_detection(obs, &mut d), VstStatus::VST_OK);
        assert_eq!(d.detected, 0);
        assert_eq!(vst_observer_destroy(&mut obs), VstStatus::VST_OK);
        assert!(obs.is_null());
        vst_robot_destroy(&mut { vrobot });
        vst_joint_destroy(&mut { joint });
    }
}

/// With a 5 Hz high-pass and a 100 Hz low-pass set through the ABI, the filtered residual
/// and the detection equal the core's observed run with the same band, bit for bit, and
/// the filter changes the residual the thresholds see.
#[test]
fn band_pass_equals_the_core_bit_for_bit() {
    use varistiff_core::observer::BandPass;
    let robot = core_robot();
    let sigma = [0.1; N];
    let mut scenario = RobotScenario::hold(&[0.0; N], &sigma);
    scenario.disturbances[0] = ExternalTorque::Pulse {
        amplitude: 10.0,
        t0: 0.1,
        duration: 0.02,
        shape: PulseShape::Rectangular,
    };
    let pd = RobotMotorPd::new(&robot, &[2000.0; N], &[50.0; N], &sigma).unwrap();
    let band = BandPass {
        low_hz: 5.0,
        high_hz: 100.0,
    };
    let settings = ObserverSettings {
        gain: vec![50.0; N],
        threshold: vec![2.0; N],
        band: Some(band),
        reaction: Reaction::None,
    };
    let mut c = ObservedController::new(&robot, pd, &settings, 1000).unwrap();
    let out = simulate_robot(
        &robot,
        &mut RobotData::new(&robot),
        &mut c,
        &scenario,
        &SimConfig::with_duration(0.2),
    )
    .unwrap();
    let sig = |name: &str, i: usize| out.signal(&format!("{name}_{}", i + 1)).unwrap().to_vec();
    let names = ["theta", "dtheta", "q", "dq", "sigma"];
    let cols: Vec<Vec<Vec<f64>>> = (0..N)
        .map(|i| names.iter().map(|n| sig(n, i)).collect())
        .collect();
    unsafe {
        let (joint, vrobot) = make_robot();
        let mut obs = null_mut();
        let (gain, thr) = ([50.0; N], [2.0; N]);
        assert_eq!(
            vst_observer_create(vrobot, gain.as_ptr(), thr.as_ptr(), N, &mut obs),
            VstStatus::VST_OK
        );
        assert_eq!(
            vst_observer_set_band(obs, band.low_hz, band.high_hz),
            VstStatus::VST_OK
        );
        let mut differs = false;
        for (k, &tk) in out.signal("t").unwrap().iter().enumerate() {
            let row = |b: usize| -> [f64; N] { std::array::from_fn(|i| cols[i][b][k]) };
            let (th, dth, q, dq, s) = (row(0), row(1), row(2), row(3), row(4));
            let m = VstRobotMeasurement {
                struct_size: size_of::<VstRobotMeasurement>(),
                n: N,
                t: tk,
                theta: th.as_ptr(),
                dtheta: dth.as_ptr(),
                q: q.as_ptr(),
                dq: dq.as_ptr(),
                sigma: s.as_ptr(),
            };
            let (mut r, mut f) = ([0.0; N], [0.0; N]);
            assert_eq!(
                vst_observer_step(obs, &m, r.as_mut_ptr(), N, null_mut()),
                VstStatus::VST_OK
            );
            assert_eq!(
                vst_observer_filtered(obs, f.as_mut_ptr(), N),
                VstStatus::VST_OK
            );
            for i in 0..N {
                assert_eq!(f[i].to_bits(), c.log().filtered[i][k].to_bits(), "step {k}");
                differs |= (f[i] - r[i]).abs() > 1e-3;
            }
        }
        assert!(differs, "the band-pass left the residual unchanged");
        let mut d = VstDetection {
            struct_size: size_of::<VstDetection>(),
            ..Default::default()
        };
        assert_eq!(vst_observer_detection(obs, &mut d), VstStatus::VST_OK);
        let core = c.detection().unwrap();
        assert_eq!((d.detected, d.t, d.joint), (1, core.t, core.joint));
        // the automatic threshold: the core's rule on the filtered residual of every step
        let mut stats = varistiff_core::observer::ResidualStats::new(N);
        for k in 0..c.log().t.len() {
            stats.add(&[c.log().filtered[0][k], c.log().filtered[1][k]]);
        }
        let mut want = [0.0; N];
        varistiff_core::observer::auto_threshold(&stats, &mut want);
        let mut auto = [0.0; N];
        assert_eq!(
            vst_observer_auto_threshold(obs, auto.as_mut_ptr(), N),
            VstStatus::VST_OK
        );
        assert_eq!(auto.map(f64::to_bits), want.map(f64::to_bits));
        assert!(
            auto[0] > varistiff_core::observer::detect::THRESHOLD_FLOOR,
            "{auto:?}"
        );
        assert_eq!(
            vst_observer_auto_threshold(obs, null_mut(), N),
            VstStatus::VST_ERR_NULL_POINTER
        );
        assert_eq!(
            vst_observer_auto_threshold(obs, auto.as_mut_ptr(), 3),
            VstStatus::VST_ERR_WRONG_SIZE
        );
        assert_eq!(vst_observer_reset(obs), VstStatus::VST_OK);
        assert_eq!(
            vst_observer_auto_threshold(obs, auto.as_mut_ptr(), N),
            VstStatus::VST_OK
        );
        assert_eq!(auto, [varistiff_core::observer::detect::THRESHOLD_FLOOR; N]);
        // bad corners, a NULL buffer, a wrong size; 0 and INFINITY remove the band
        for (lo, hi) in [
            (-1.0, 10.0),
            (10.0, 10.0),
            (f64::NAN, 10.0),
            (1.0, f64::NAN),
        ] {
            assert_ne!(
                vst_observer_set_band(obs, lo, hi),
                VstStatus::VST_OK,
                "{lo} {hi}"
            );
        }
        let mut f = [0.0; N];
        assert_eq!(
            vst_observer_filtered(obs, null_mut(), N),
            VstStatus::VST_ERR_NULL_POINTER
        );
        assert_eq!(
            vst_observer_filtered(obs, f.as_mut_ptr(), 1),
            VstStatus::VST_ERR_WRONG_SIZE
        );
        assert_eq!(
            vst_observer_set_band(obs, 0.0, f64::INFINITY),
            VstStatus::VST_OK
        );
        assert_eq!(vst_observer_destroy(&mut obs), VstStatus::VST_OK);
        assert_eq!(
            vst_observer_set_band(obs, 1.0, 10.0),
            VstStatus::VST_ERR_NULL_POINTER
        );
        vst_robot_destroy(&mut { vrobot });
        vst_joint_destroy(&mut { joint });
    }
}

#[test]
fn bad_observer_inputs_give_error_codes() {
    unsafe {
        let (joint, robot) = make_robot();
        let mut obs = null_mut();
        let (gain, thr) = ([50.0; N], [2.0; N]);
        assert_eq!(
            vst_observer_create(robot, [0.0; N].as_ptr(), thr.as_ptr(), N, &mut obs),
            VstStatus::VST_ERR_OUT_OF_RANGE
        );
        assert!(obs.is_null());
        assert_eq!(
            vst_observer_create(robot, gain.as_ptr(), [f64::NAN; N].as_ptr(), N, &mut obs),
            VstStatus::VST_ERR_NON_FINITE
        );
        assert_eq!(
            vst_observer_create(robot, gain.as_ptr(), thr.as_ptr(), 3, &mut obs),
            VstStatus::VST_ERR_WRONG_SIZE
        );
        assert_eq!(
            vst_observer_create(null(), gain.as_ptr(), thr.as_ptr(), N, &mut obs),
            VstStatus::VST_ERR_NULL_POINTER
        );
        assert_eq!(
            vst_observer_create(robot, gain.as_ptr(), thr.as_ptr(), N, &mut obs),
            VstStatus::VST_OK
        );
        let z = [0.0; N];
        let m = VstRobotMeasurement {
            struct_size: size_of::<VstRobotMeasurement>(),
            n: N,
            t: 0.0,
            theta: z.as_ptr(),
            dtheta: z.as_ptr(),
            q: z.as_ptr(),
            dq: z.as_ptr(),
            sigma: [0.1; N].as_ptr(),
        };
        let mut r = [0.0; N];
        assert_eq!(
            vst_observer_step(obs, &m, r.as_mut_ptr(), 1, null_mut()),
            VstStatus::VST_ERR_WRONG_SIZE
        );
        assert_eq!(
            vst_observer_step(obs, &m, null_mut(), N, null_mut()),
            VstStatus::VST_ERR_NULL_POINTER
        );
        let mut d = VstDetection::default();
        assert_eq!(
            vst_observer_detection(obs, &mut d),
            VstStatus::VST_ERR_WRONG_SIZE
        );
        // a destroyed observer: the caller's pointer is NULL afterwards
        assert_eq!(vst_observer_destroy(&mut obs), VstStatus::VST_OK);
        assert_eq!(
            vst_observer_step(obs, &m, r.as_mut_ptr(), N, null_mut()),
            VstStatus::VST_ERR_NULL_POINTER
        );
        assert_eq!(vst_observer_reset(obs), VstStatus::VST_ERR_NULL_POINTER);
        assert_eq!(vst_observer_destroy(&mut obs), VstStatus::VST_OK);
        // a robot handle passed as an observer is not a live observer
        assert_eq!(
            vst_observer_reset(robot.cast()),
            VstStatus::VST_ERR_INVALID_HANDLE
        );
        vst_robot_destroy(&mut { robot });
        vst_joint_destroy(&mut { joint });
    }
}

#[test]
fn retract_distance_is_the_cores_default() {
    assert_eq!(
        VST_RETRACT_DISTANCE.to_bits(),
        Reaction::DEFAULT_RETRACT.to_bits()
    );
}

/// `vst_observer_step_torque` fed the element's torque at the measured state equals
/// `vst_observer_step` bit for bit; NULL, wrong sizes, NaN and a destroyed observer give
/// their error codes.
#[test]
fn step_torque_equals_step_fed_the_element_torque_and_checks_its_input() {
    let robot_c = core_robot();
    unsafe {
        let (joint, robot) = make_robot();
        let (gain, thr) = ([50.0; N], [f64::INFINITY; N]);
        let (mut a, mut b) = (null_mut(), null_mut());
        for o in [&mut a, &mut b] {
            assert_eq!(
                vst_observer_create(robot, gain.as_ptr(), thr.as_ptr(), N, o),
                VstStatus::VST_OK
            );
        }
        let sigma = [0.1, 0.2];
        for k in 0..50 {
            let t = k as f64 * 1e-3;
            let q = [0.3 * (3.0 * t).sin(), 0.1 - 0.4 * t];
            let th = [q[0] + 0.04 * (5.0 * t).cos(), q[1] - 0.02];
            let (dq, dth) = ([0.9 * (3.0 * t).cos(), -0.4], [0.2, -0.4]);
            let m = VstRobotMeasurement {
                struct_size: size_of::<VstRobotMeasurement>(),
                n: N,
                t,
                theta: th.as_ptr(),
                dtheta: dth.as_ptr(),
                q: q.as_ptr(),
                dq: dq.as_ptr(),
                sigma: sigma.as_ptr(),
            };
            let tau: [f64; N] = std::array::from_fn(|i| {
                let sp = robot_c.transmissions()[i].spring(&varistiff_core::dynamics::State {
                    theta: th[i],
                    q: q[i],
                    sigma: sigma[i],
                    dtheta: dth[i],
                    dq: dq[i],
                    dsigma: 0.0,
                });
                sp.element.tau + sp.stop.tau
            });
            let (mut ra, mut rb) = ([0.0; N], [0.0; N]);
            assert_eq!(
                vst_observer_step(a, &m, ra.as_mut_ptr(), N, null_mut()),
                VstStatus::VST_OK
            );
            assert_eq!(
                vst_observer_step_torque(b, &m, tau.as_ptr(), N, rb.as_mut_ptr(), N, null_mut()),
                VstStatus::VST_OK
            );
            assert_eq!(ra.map(f64::to_bits), rb.map(f64::to_bits), "step {k}");
            if k == 49 {
                assert!(ra.iter().any(|r| r.abs() > 1e-3), "{ra:?}");
                let mut r = [0.0; N];
                let step = |tau: *const f64, n_tau: usize, r: &mut [f64; N]| {
                    vst_observer_step_torque(b, &m, tau, n_tau, r.as_mut_ptr(), N, null_mut())
                };
                assert_eq!(step(null(), N, &mut r), VstStatus::VST_ERR_NULL_POINTER);
                assert_eq!(step(tau.as_ptr(), 1, &mut r), VstStatus::VST_ERR_WRONG_SIZE);
                assert_eq!(
                    step([0.0, f64::NAN].as_ptr(), N, &mut r),
                    VstStatus::VST_ERR_NON_FINITE
                );
                assert_eq!(
                    vst_observer_step_torque(b, &m, tau.as_ptr(), N, null_mut(), N, null_mut()),
                    VstStatus::VST_ERR_NULL_POINTER
                );
            }
        }
        assert_eq!(vst_observer_destroy(&mut b), VstStatus::VST_OK);
        let z = [0.0; N];
        let m = VstRobotMeasurement {
            struct_size: size_of::<VstRobotMeasurement>(),
            n: N,
            t: 1.0,
            theta: z.as_ptr(),
            dtheta: z.as_ptr(),
            q: z.as_ptr(),
            dq: z.as_ptr(),
            sigma: sigma.as_ptr(),
        };
        let mut r = [0.0; N];
        assert_eq!(
            vst_observer_step_torque(b, &m, z.as_ptr(), N, r.as_mut_ptr(), N, null_mut()),
            VstStatus::VST_ERR_NULL_POINTER
        );
        assert_eq!(
            vst_observer_step_torque(
                robot.cast(),
                &m,
                z.as_ptr(),
                N,
                r.as_mut_ptr(),
                N,
                null_mut()
            ),
            VstStatus::VST_ERR_INVALID_HANDLE
        );
        vst_observer_destroy(&mut a);
        vst_robot_destroy(&mut { robot });
        vst_joint_destroy(&mut { joint });
    }
}
