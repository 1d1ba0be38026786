//! The C ABI's joint plant is the core's `JointStepper` (issues 27, 31): with
//! `VstPlantConfig::integrator` = adaptive (or semi-implicit Euler) and the tolerances
//! given, the plant stepped through the ABI in the simulator's loop under the CLI's default
//! controller logs the rows of the core's `simulate` with the same integrator, bit for bit;
//! bad integrator values and tolerances are typed status codes, and a caller built
//! against ABI 0.2's smaller `VstPlantConfig` still gets a plant (the defaults' RK4).

use std::ffi::CStr;
use std::ptr;
use varistiff::joint::{vst_joint_create_builtin, vst_joint_destroy, VstJoint};
use varistiff::plant::*;
use varistiff::types::{VstCommand, VstMeasurement, VstState};
use varistiff::VstStatus;
use varistiff_core::controller::{Controller, Measurement};
use varistiff_core::dynamics::{ModelKind, Plant, PlantParams, State};
use varistiff_core::signals::SIGNALS;
use varistiff_core::sim::{
    simulate, ExternalTorque, Integrator, Reference, Scenario, SimConfig, SimResult, Tolerance,
    ATOL_RANGE, RTOL_RANGE,
};
use varistiff_core::spec::ControllerSpec;
use varistiff_test_support::counted;

/// The time and (theta, q, dtheta, dq) a divergence message names after "state at t =".
fn named_state(msg: &str) -> (f64, [f64; 4]) {
    let rest = &msg[msg.find("state at t = ").expect(msg) + "state at t = ".len()..];
    let number = |s: &str| -> f64 {
        let end = s
            .find(|c: char| !(c.is_ascii_digit() || "+-.e".contains(c)))
            .unwrap_or(s.len());
        s[..end].parse().expect(msg)
    };
    let t = number(rest);
    let mut v = [0.0; 4];
    for (i, name) in ["theta = ", "q = ", "dtheta = ", "dq = "]
        .iter()
        .enumerate()
    {
        let at = rest.find(&format!(" {name}")).expect(msg) + name.len() + 1;
        v[i] = number(&rest[at..]);
    }
    (t, v)
}

use crate::common::last_message as message;

unsafe fn builtin(name: &CStr) -> *mut VstJoint {
    let mut joint = ptr::null_mut();
    assert_eq!(
        unsafe { vst_joint_create_builtin(name.as_ptr(), &mut joint) },
        VstStatus::VST_OK
    );
    joint
}

/// The scenario of both runs: a smooth step of the link with a constant external torque
/// on it from t = 0 (the C caller hands it over with every command).
fn scenario(sigma: f64) -> Scenario {
    Scenario {
        initial: State::at_rest(0.0, 0.0, sigma),
        reference: Reference::SmoothStep {
            q0: 0.0,
            q1: 0.4,
            t0: 0.2,
            duration: 0.5,
        },
        disturbance: ExternalTorque::Constant { tau: 0.3, t0: 0.0 },
    }
}

/// Runs the core's `simulate` and the ABI's plant in the simulator's loop under the CLI's
/// default controller (one built for each), asserts every logged row bit-equal, and
/// returns the core's run and the ABI plant's final state.
fn abi_loop_equals_simulate(integrator: Integrator, duration: f64) -> (SimResult, VstState) {
    unsafe {
        let joint = builtin(c"vs_joint");
        let core_joint = varistiff_core::catalog::by_name("vs_joint")
            .unwrap()
            .unwrap();
        let spec = ControllerSpec::default();
        let sigma = spec.sigma(&core_joint);
        let scenario = scenario(sigma);
        let config = SimConfig {
            integrator,
            ..SimConfig::with_duration(duration)
        };
        let plant = Plant::new(core_joint.clone(), PlantParams::new(ModelKind::default())).unwrap();
        let mut ctrl = spec.build(&core_joint, 0.0).unwrap();
        let run = simulate(&plant, &mut ctrl, &scenario, &config).unwrap();
        assert!(run.completed());

        let mut pc: VstPlantConfig = std::mem::zeroed();
        assert_eq!(vst_plant_config_default(&mut pc), VstStatus::VST_OK);
        (pc.integrator, pc.rtol, pc.atol) = match integrator {
            Integrator::Rk4 => (VstIntegrator::VST_INTEGRATOR_RK4 as u32, pc.rtol, pc.atol),
            Integrator::SemiImplicitEuler => (
                VstIntegrator::VST_INTEGRATOR_SEMI_IMPLICIT_EULER as u32,
                pc.rtol,
                pc.atol,
            ),
            Integrator::Adaptive(tol) => (
                VstIntegrator::VST_INTEGRATOR_ADAPTIVE as u32,
                tol.rtol,
                tol.atol,
            ),
        };
        let mut p = ptr::null_mut();
        assert_eq!(vst_plant_create(joint, &pc, &mut p), VstStatus::VST_OK);
        let s0 = VstState::from(&scenario.initial);
        assert_eq!(vst_plant_set_state(p, &s0, 0.0), VstStatus::VST_OK);
        let mut c_ctrl = spec.build(&core_joint, 0.0).unwrap();
        let (mut n_sub, mut n_periods) = (0, 0);
        let st = vst_sim_timing(
            config.control_dt,
            config.physics_dt,
            duration,
            &mut n_sub,
            &mut n_periods,
        );
        assert_eq!(st, VstStatus::VST_OK);
        assert_eq!(run.len(), n_periods as usize + 1);
        let mut row = vec![0.0; vst_signal_count()];
        for k in 0..=n_periods as usize {
            let t = k as f64 * config.control_dt;
            let r = scenario.reference.sample(t);
            let mut m = VstMeasurement::default();
            assert_eq!(vst_plant_measure(p, t, &mut m), VstStatus::VST_OK);
            let cmd = VstCommand::from(&c_ctrl.step(&Measurement::from(&m), &r).unwrap());
            let tau_ext = scenario.disturbance.torque(t, m.q, m.dq);
            assert_eq!(vst_plant_apply_command(p, &cmd, tau_ext), VstStatus::VST_OK);
            let st = vst_plant_log_row(p, t, &cmd, r.q, row.as_mut_ptr(), row.len());
            assert_eq!(st, VstStatus::VST_OK);
            for (i, s) in SIGNALS.iter().enumerate() {
                let logged = run.signal(s.name).unwrap()[k];
                assert_eq!(row[i].to_bits(), logged.to_bits(), "{} at t = {t}", s.name);
            }
            if k < n_periods as usize {
                assert_eq!(
                    vst_plant_step(p, config.physics_dt, n_sub),
                    VstStatus::VST_OK,
                    "{}",
                    message()
                );
            }
        }
        let (mut s, mut t) = (VstState::default(), 0.0);
        assert_eq!(vst_plant_get_state(p, &mut s, &mut t), VstStatus::VST_OK);
        // the simulator's clock: n_periods control periods
        assert_eq!(t, n_periods as f64 * config.control_dt);
        vst_plant_destroy(&mut p);
        let mut joint = joint;
        vst_joint_destroy(&mut joint);
        (run, s)
    }
}

/// The adaptive pair through the ABI, 3 s of the CLI's default controller moving the link
/// under a load: every row (state, derivative, energies, command) is `simulate`'s with the
/// same tolerances, bit for bit (the same stepper, clock and step-size memory). The
/// tolerances reach the pair: a looser rtol gives another trajectory, and both stay near
/// RK4's at 10 kHz.
#[test]
fn the_adaptive_abi_plant_under_a_controller_is_simulate_bit_for_bit() {
    let tight = Tolerance {
        rtol: 1e-9,
        atol: 1e-11,
    };
    let (run, end) = abi_loop_equals_simulate(Integrator::Adaptive(tight), 3.0);
    let q = run.signal("q").unwrap();
    let q_end = *q.last().unwrap();
    assert_eq!(end.q, q_end);
    assert!(
        (q_end - 0.4).abs() < 0.05,
        "the link follows the step: {q_end}"
    );
    assert!(run.work.accepted > 0);

    // RK4 at the default 10 kHz through the same loop, and a looser adaptive run
    let (rk4, _) = abi_loop_equals_simulate(Integrator::Rk4, 3.0);
    let loose = Tolerance {
        rtol: 1e-5,
        atol: 1e-7,
    };
    let (looser, _) = abi_loop_equals_simulate(Integrator::Adaptive(loose), 3.0);
    let q_rk4 = rk4.signal("q").unwrap();
    let q_loose = looser.signal("q").unwrap();
    let gap = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    // both are within their error of the same solution: the tight pair's (rtol 1e-9 of
    // |q| <= 0.4 rad) and RK4's at h = 0.1 ms (smaller)
    assert!(gap(q, q_rk4) < 1e-9, "{}", gap(q, q_rk4));
    assert!(gap(q, q_loose) > 0.0, "rtol reached the pair");
    assert!(looser.work.accepted < run.work.accepted);
}

/// Semi-implicit Euler through the ABI is the simulator's too.
#[test]
fn the_semi_implicit_abi_plant_is_simulate_bit_for_bit() {
    abi_loop_equals_simulate(Integrator::SemiImplicitEuler, 0.5);
}

/// The defaults are the core's: integrator RK4 (`SimConfig::default()`), tolerances
/// `Tolerance::default()`.
#[test]
fn the_config_defaults_are_the_cores() {
    let mut pc: VstPlantConfig = unsafe { std::mem::zeroed() };
    assert_eq!(
        unsafe { vst_plant_config_default(&mut pc) },
        VstStatus::VST_OK
    );
    assert_eq!(SimConfig::default().integrator, Integrator::Rk4);
    assert_eq!(pc.integrator, VstIntegrator::VST_INTEGRATOR_RK4 as u32);
    assert_eq!((pc.rtol, pc.atol), {
        let t = Tolerance::default();
        (t.rtol, t.atol)
    });
    assert_eq!(pc.struct_size, std::mem::size_of::<VstPlantConfig>());
}

/// A bad integrator value is `VST_ERR_INVALID_ARGUMENT`; rtol or atol <= 0 or outside
/// their ranges `VST_ERR_OUT_OF_RANGE`, NaN or infinite `VST_ERR_NON_FINITE` (checked
/// whatever the integrator); each message names the field, and no plant is made.
#[test]
fn bad_integrators_and_tolerances_are_typed_errors() {
    unsafe {
        let joint = builtin(c"vs_joint");
        let mut good: VstPlantConfig = std::mem::zeroed();
        vst_plant_config_default(&mut good);
        let adaptive = VstIntegrator::VST_INTEGRATOR_ADAPTIVE as u32;
        let cases: Vec<(VstPlantConfig, VstStatus, &str)> = vec![
            (
                VstPlantConfig {
                    integrator: 3,
                    ..good
                },
                VstStatus::VST_ERR_INVALID_ARGUMENT,
                "integrator",
            ),
            (
                VstPlantConfig {
                    integrator: u32::MAX,
                    ..good
                },
                VstStatus::VST_ERR_INVALID_ARGUMENT,
                "integrator",
            ),
        ]
        .into_iter()
        .chain(
            [adaptive, VstIntegrator::VST_INTEGRATOR_RK4 as u32]
                .into_iter()
                .flat_map(|integrator| {
                    let base = VstPlantConfig { integrator, ..good };
                    [
                        (0.0, VstStatus::VST_ERR_OUT_OF_RANGE),
                        (-1e-6, VstStatus::VST_ERR_OUT_OF_RANGE),
                        (f64::NAN, VstStatus::VST_ERR_NON_FINITE),
                        (f64::INFINITY, VstStatus::VST_ERR_NON_FINITE),
                    ]
                    .into_iter()
                    .flat_map(move |(v, status)| {
                        [
                            (VstPlantConfig { rtol: v, ..base }, status, "rtol"),
                            (VstPlantConfig { atol: v, ..base }, status, "atol"),
                        ]
                    })
                    .chain([
                        // just outside the core's ranges
                        (
                            VstPlantConfig {
                                rtol: RTOL_RANGE.1 * 1.5,
                                ..base
                            },
                            VstStatus::VST_ERR_OUT_OF_RANGE,
                            "rtol",
                        ),
                        (
                            VstPlantConfig {
                                atol: ATOL_RANGE.0 / 2.0,
                                ..base
                            },
                            VstStatus::VST_ERR_OUT_OF_RANGE,
                            "atol",
                        ),
                    ])
                }),
        )
        .collect();
        for (cfg, status, name) in cases {
            let mut p = std::ptr::dangling_mut::<VstPlant>();
            assert_eq!(vst_plant_create(joint, &cfg, &mut p), status, "{cfg:?}");
            assert!(p.is_null());
            assert!(message().contains(name), "{name}: {}", message());
        }
        // the range's ends are valid
        let mut p = ptr::null_mut();
        let edge = VstPlantConfig {
            integrator: adaptive,
            rtol: RTOL_RANGE.0,
            atol: ATOL_RANGE.1,
            ..good
        };
        assert_eq!(vst_plant_create(joint, &edge, &mut p), VstStatus::VST_OK);
        vst_plant_destroy(&mut p);
        let mut joint = joint;
        vst_joint_destroy(&mut joint);
    }
}

/// ABI 0.2's struct: the prefix of today's up to `max_rate`, 56 bytes
#[repr(C)]
struct ConfigV03 {
    struct_size: usize,
    model: u32,
    gravity_mass: f64,
    gravity_com: f64,
    gravity_g: f64,
    max_angle: f64,
    max_rate: f64,
}

/// A caller built against ABI 0.3 (its `struct_size`, 56) gets the plant it asked for with
/// the integrator and tolerances at their defaults: the same trajectory as today's
/// default config, bit for bit; its fields are read, not the bytes after them; any other
/// size is `VST_ERR_WRONG_SIZE`.
#[test]
fn a_config_of_abi_0_3_still_makes_its_plant() {
    unsafe {
        assert_eq!(std::mem::size_of::<ConfigV03>(), 56);
        let joint = builtin(c"vs_joint");
        let mut cfg: VstPlantConfig = std::mem::zeroed();
        vst_plant_config_default(&mut cfg);
        cfg.model = VstModelKind::VST_MODEL_REDUCED as u32;
        cfg.gravity_mass = 0.5;
        cfg.gravity_com = 0.1;
        let old = ConfigV03 {
            struct_size: 56,
            model: cfg.model,
            gravity_mass: cfg.gravity_mass,
            gravity_com: cfg.gravity_com,
            gravity_g: cfg.gravity_g,
            max_angle: cfg.max_angle,
            max_rate: cfg.max_rate,
        };
        // an old caller's struct on the heap, exactly 56 bytes: a read past it would be
        // caught by valgrind or ASan (and the values after it are not looked at)
        let boxed = Box::new(old);
        let mut a = ptr::null_mut();
        let st = vst_plant_create(joint, (&*boxed as *const ConfigV03).cast(), &mut a);
        assert_eq!(st, VstStatus::VST_OK, "{}", message());
        let mut b = ptr::null_mut();
        assert_eq!(vst_plant_create(joint, &cfg, &mut b), VstStatus::VST_OK);
        let cmd = VstCommand {
            tau_theta: 0.8,
            sigma_d: 0.03,
            ..VstCommand::default()
        };
        let s0 = VstState {
            sigma: 0.03,
            ..VstState::default()
        };
        for p in [a, b] {
            assert_eq!(vst_plant_set_state(p, &s0, 0.0), VstStatus::VST_OK);
        }
        for _ in 0..50 {
            for p in [a, b] {
                assert_eq!(vst_plant_apply_command(p, &cmd, 0.1), VstStatus::VST_OK);
                assert_eq!(vst_plant_step(p, 1e-4, 10), VstStatus::VST_OK);
            }
        }
        let (mut sa, mut sb, mut t) = (VstState::default(), VstState::default(), 0.0);
        vst_plant_get_state(a, &mut sa, &mut t);
        vst_plant_get_state(b, &mut sb, &mut t);
        assert_eq!(sa, sb);
        assert!(sa.q.abs() > 1e-4, "the plant moved: {sa:?}");
        // the gravity load of the old struct was read: a plant without it moves otherwise
        let mut c = ptr::null_mut();
        cfg.gravity_mass = 0.0;
        assert_eq!(vst_plant_create(joint, &cfg, &mut c), VstStatus::VST_OK);
        vst_plant_set_state(c, &s0, 0.0);
        for _ in 0..50 {
            vst_plant_apply_command(c, &cmd, 0.1);
            vst_plant_step(c, 1e-4, 10);
        }
        let mut sc = VstState::default();
        vst_plant_get_state(c, &mut sc, &mut t);
        assert_ne!(sa.q, sc.q);

        for size in [0, 8, 48, 55, 57, std::mem::size_of::<VstPlantConfig>() + 8] {
            let mut bad = cfg;
            bad.struct_size = size;
            let mut p = ptr::null_mut();
            assert_eq!(
                vst_plant_create(joint, &bad, &mut p),
                VstStatus::VST_ERR_WRONG_SIZE,
                "{size}"
            );
            assert!(p.is_null());
        }
        for mut p in [a, b, c] {
            vst_plant_destroy(&mut p);
        }
        let mut joint = joint;
        vst_joint_destroy(&mut joint);
    }
}

/// The plant's clock is the simulator's: t_0 + k T after k periods of T since
/// `vst_plant_set_state(.., t_0)`, back to t_0 (and the state then) on reset; with the
/// adaptive integrator too, whose reset restarts the step-size memory (the same periods
/// again give the same state, bit for bit).
#[test]
fn the_clock_is_the_simulators_and_reset_restarts_it() {
    unsafe {
        let joint = builtin(c"vs_joint");
        let mut cfg: VstPlantConfig = std::mem::zeroed();
        vst_plant_config_default(&mut cfg);
        cfg.integrator = VstIntegrator::VST_INTEGRATOR_ADAPTIVE as u32;
        let mut p = ptr::null_mut();
        assert_eq!(vst_plant_create(joint, &cfg, &mut p), VstStatus::VST_OK);
        let s0 = VstState {
            sigma: 0.03,
            ..VstState::default()
        };
        let t0 = 0.25;
        assert_eq!(vst_plant_set_state(p, &s0, t0), VstStatus::VST_OK);
        let cmd = VstCommand {
            tau_theta: 0.5,
            sigma_d: 0.03,
            ..VstCommand::default()
        };
        let run = |p: *mut VstPlant| {
            for _ in 0..30 {
                assert_eq!(vst_plant_apply_command(p, &cmd, 0.0), VstStatus::VST_OK);
                assert_eq!(vst_plant_step(p, 1e-4, 10), VstStatus::VST_OK);
            }
            let (mut s, mut t) = (VstState::default(), 0.0);
            vst_plant_get_state(p, &mut s, &mut t);
            (s, t)
        };
        let (s1, t1) = run(p);
        assert_eq!(t1, t0 + 30.0 * (10.0 * 1e-4));
        assert!(s1.q != 0.0);
        // no steps: nothing happens
        assert_eq!(vst_plant_step(p, 1e-4, 0), VstStatus::VST_OK);
        let (mut s, mut t) = (VstState::default(), 0.0);
        vst_plant_get_state(p, &mut s, &mut t);
        assert_eq!((s, t), (s1, t1));
        // too long a period for the adaptive integrator: a typed error, nothing changes
        assert_eq!(
            vst_plant_step(p, 1e-4, 200_000),
            VstStatus::VST_ERR_INVALID_ARGUMENT
        );
        vst_plant_get_state(p, &mut s, &mut t);
        assert_eq!((s, t), (s1, t1));
        assert_eq!(vst_plant_reset(p), VstStatus::VST_OK);
        vst_plant_get_state(p, &mut s, &mut t);
        assert_eq!((s, t), (s0, t0));
        assert_eq!(run(p), (s1, t1));
        vst_plant_destroy(&mut p);
        let mut joint = joint;
        vst_joint_destroy(&mut joint);
    }
}

/// The adaptive plant's command, log, step, set_state and reset make no allocation (the
/// pair's workspace lives in the handle), and neither does a failing step.
#[test]
fn adaptive_steps_do_not_allocate() {
    unsafe {
        let joint = builtin(c"vs_joint");
        let mut cfg: VstPlantConfig = std::mem::zeroed();
        vst_plant_config_default(&mut cfg);
        cfg.integrator = VstIntegrator::VST_INTEGRATOR_ADAPTIVE as u32;
        let mut p = ptr::null_mut();
        assert_eq!(vst_plant_create(joint, &cfg, &mut p), VstStatus::VST_OK);
        let s0 = VstState {
            sigma: 0.03,
            ..VstState::default()
        };
        let cmd = VstCommand {
            tau_theta: 0.5,
            sigma_d: 0.03,
            ..VstCommand::default()
        };
        let mut row = vec![0.0; vst_signal_count()];
        // warm-up outside the counted region (thread-local setup)
        assert_eq!(vst_plant_set_state(p, &s0, 0.0), VstStatus::VST_OK);
        vst_plant_step(p, -1.0, 1);
        let ((), n_alloc) = varistiff_test_support::counted(|| {
            for round in 0..2 {
                assert_eq!(vst_plant_set_state(p, &s0, 0.1), VstStatus::VST_OK);
                for k in 0..200 {
                    let t = 0.1 + f64::from(k) * 1e-3;
                    assert_eq!(vst_plant_apply_command(p, &cmd, 0.2), VstStatus::VST_OK);
                    let st = vst_plant_log_row(p, t, &cmd, 0.0, row.as_mut_ptr(), row.len());
                    assert_eq!(st, VstStatus::VST_OK);
                    assert_eq!(vst_plant_step(p, 1e-4, 10), VstStatus::VST_OK);
                }
                assert_eq!(vst_plant_step(p, 0.0, 10), VstStatus::VST_ERR_OUT_OF_RANGE);
                assert_eq!(
                    vst_plant_step(p, 1e-4, 200_000),
                    VstStatus::VST_ERR_INVALID_ARGUMENT
                );
                if round == 0 {
                    assert_eq!(vst_plant_reset(p), VstStatus::VST_OK);
                }
            }
        });
        assert_eq!(
            n_alloc, 0,
            "{n_alloc} allocations in the adaptive plant's calls"
        );
        vst_plant_destroy(&mut p);
        let mut joint = joint;
        vst_joint_destroy(&mut joint);
    }
}

/// A divergence stops the period: both integrators keep the last good step (within the
/// bounds, past the period's start), as the core's stepper and `simulate` do; the time
/// stays at the start of the failed period. The message names that state (theta, q,
/// dtheta, dq, to the six digits it prints) and its time, inside the failed period, and
/// the failing step allocates nothing. A state beyond the
/// element's deflection limit is refused by set_state.
#[test]
fn a_divergence_keeps_the_last_good_step_and_a_bad_state_is_refused() {
    unsafe {
        let joint = builtin(c"vs_joint");
        for integrator in [
            VstIntegrator::VST_INTEGRATOR_RK4,
            VstIntegrator::VST_INTEGRATOR_ADAPTIVE,
        ] {
            let mut cfg: VstPlantConfig = std::mem::zeroed();
            vst_plant_config_default(&mut cfg);
            cfg.integrator = integrator as u32;
            cfg.max_rate = 0.5;
            let mut p = ptr::null_mut();
            assert_eq!(vst_plant_create(joint, &cfg, &mut p), VstStatus::VST_OK);
            let s0 = VstState {
                sigma: 0.03,
                ..VstState::default()
            };
            assert_eq!(vst_plant_set_state(p, &s0, 0.0), VstStatus::VST_OK);
            let cmd = VstCommand {
                tau_theta: 50.0,
                sigma_d: 0.03,
                ..VstCommand::default()
            };
            let (mut s, mut t) = (VstState::default(), 0.0);
            let mut status = VstStatus::VST_OK;
            let mut k = 0;
            let mut n_alloc = 0;
            while status == VstStatus::VST_OK && k < 1000 {
                vst_plant_get_state(p, &mut s, &mut t);
                assert_eq!(vst_plant_apply_command(p, &cmd, 0.0), VstStatus::VST_OK);
                (status, n_alloc) = counted(|| vst_plant_step(p, 1e-4, 100));
                k += 1;
            }
            assert_eq!(status, VstStatus::VST_ERR_DIVERGED, "{integrator:?}");
            assert_eq!(n_alloc, 0, "{integrator:?}: the failing step allocated");
            let msg = message();
            assert!(msg.contains("max_rate"), "{msg}");
            let (mut s_end, mut t_end) = (VstState::default(), 0.0);
            vst_plant_get_state(p, &mut s_end, &mut t_end);
            let (t_state, named) = named_state(&msg);
            assert!(t <= t_state && t_state < t + 1e-2, "{integrator:?}: {msg}");
            for (v, x) in named
                .iter()
                .zip([s_end.theta, s_end.q, s_end.dtheta, s_end.dq])
            {
                assert!(
                    (v - x).abs() <= 1e-5 * x.abs().max(1e-4),
                    "{integrator:?}: {msg}"
                );
            }
            assert_eq!(
                t_end, t,
                "the clock stays at the start of the failed period"
            );
            assert!(
                s_end.dtheta.abs() <= 0.5 && s_end.dq.abs() <= 0.5,
                "{integrator:?}: {s_end:?}"
            );
            // the good steps of the failing period before the bad one are kept
            assert!(
                s_end.dtheta.abs() > s.dtheta.abs(),
                "{integrator:?}: {s:?} {s_end:?}"
            );
            // far beyond the deflection limit
            let bad = VstState { theta: 10.0, ..s0 };
            assert_eq!(
                vst_plant_set_state(p, &bad, 0.0),
                VstStatus::VST_ERR_OUT_OF_RANGE
            );
            assert!(message().contains("phi"), "{}", message());
            vst_plant_destroy(&mut p);
        }
        let mut joint = joint;
        vst_joint_destroy(&mut joint);
    }
}
