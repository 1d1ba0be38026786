//! The C ABI's signal table is the core's: names, units and descriptions, and the row of
//! `vst_plant_log_row`, which equals the core simulator's logged row bit for bit when the
//! plant is driven through the ABI in the simulator's loop.

use std::ffi::CStr;
use std::ptr;
use varistiff::joint::{
    vst_joint_create_builtin, vst_joint_destroy, vst_joint_sigma_from_fraction,
};
use varistiff::plant::*;
use varistiff::types::{VstCommand, VstMeasurement, VstState};
use varistiff::VstStatus;
use varistiff_core::controller::{Command, Controller, Gains, Measurement, ReferenceSample};
use varistiff_core::dynamics::{ModelKind, Plant, PlantParams, State};
use varistiff_core::signals::{N_SIGNALS, SIGNALS};
use varistiff_core::sim::{simulate, Reference, Scenario, SimConfig};

fn text(p: *const core::ffi::c_char) -> &'static str {
    assert!(!p.is_null());
    unsafe { CStr::from_ptr(p) }.to_str().unwrap()
}

#[test]
fn names_units_and_descriptions_are_the_cores() {
    assert_eq!(vst_signal_count(), N_SIGNALS);
    for (i, s) in SIGNALS.iter().enumerate() {
        assert_eq!(text(vst_signal_name(i)), s.name);
        assert_eq!(text(vst_signal_unit(i)), s.unit);
        assert_eq!(text(vst_signal_description(i)), s.description);
    }
    let n = vst_signal_count();
    assert!(vst_signal_name(n).is_null() && vst_signal_unit(n).is_null());
    assert!(vst_signal_description(n).is_null());
}

/// A PD with a varying set-point and a bound flag, so that every command field of the
/// row moves (the same arithmetic on either side).
struct Probe;

impl Controller for Probe {
    fn step(&mut self, m: &Measurement, r: &ReferenceSample) -> varistiff_core::Result<Command> {
        let gains = Gains {
            kp: 40.0 + m.t,
            kd: 1.5,
            kt: 0.1,
            ks: 0.01,
        };
        let theta_d = r.q + 0.01 * m.t;
        Ok(Command {
            tau_theta: gains.kp * (theta_d - m.theta) - gains.kd * m.dtheta,
            sigma_d: m.sigma + 0.05 * (0.5 - m.t).max(0.0),
            theta_d,
            tau_d: 0.3 * m.t,
            gains,
            bounds_active: m.t > 0.1,
        })
    }
}

#[test]
fn the_abi_row_is_the_simulators_row() {
    unsafe {
        let mut joint = ptr::null_mut();
        assert_eq!(
            vst_joint_create_builtin(c"vs_joint".as_ptr(), &mut joint),
            VstStatus::VST_OK
        );
        let mut sigma = 0.0;
        vst_joint_sigma_from_fraction(joint, 0.4, &mut sigma);
        let mut cfg: VstPlantConfig = std::mem::zeroed();
        vst_plant_config_default(&mut cfg);
        let mut plant = ptr::null_mut();
        assert_eq!(vst_plant_create(joint, &cfg, &mut plant), VstStatus::VST_OK);
        let s0 = VstState {
            sigma,
            ..VstState::default()
        };
        assert_eq!(vst_plant_set_state(plant, &s0, 0.0), VstStatus::VST_OK);

        // the core's run of the same loop (the ABI plant's defaults are the core's)
        let core_plant = Plant::new(
            varistiff_core::catalog::by_name("vs_joint")
                .unwrap()
                .unwrap(),
            PlantParams::new(ModelKind::default()),
        )
        .unwrap();
        let config = SimConfig::with_duration(0.3);
        let scenario = Scenario {
            initial: State::at_rest(0.0, 0.0, sigma),
            reference: Reference::Hold { q: 0.2 },
            ..Scenario::hold(0.0, sigma)
        };
        let run = simulate(&core_plant, &mut Probe, &scenario, &config).unwrap();
        assert!(run.completed());

        let (mut n_sub, mut n_periods) = (0, 0);
        let st = vst_sim_timing(
            config.control_dt,
            config.physics_dt,
            0.3,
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
            assert_eq!(vst_plant_measure(plant, t, &mut m), VstStatus::VST_OK);
            let cmd = VstCommand::from(&Probe.step(&Measurement::from(&m), &r).unwrap());
            assert_eq!(vst_plant_apply_command(plant, &cmd, 0.0), VstStatus::VST_OK);
            let st = vst_plant_log_row(plant, t, &cmd, r.q, row.as_mut_ptr(), row.len());
            assert_eq!(st, VstStatus::VST_OK);
            for (i, s) in SIGNALS.iter().enumerate() {
                let logged = run.signal(s.name).unwrap()[k];
                assert_eq!(row[i].to_bits(), logged.to_bits(), "{} at t = {t}", s.name);
            }
            if k < n_periods as usize {
                assert_eq!(
                    vst_plant_step(plant, config.physics_dt, n_sub),
                    VstStatus::VST_OK
                );
            }
        }
        // the row's length is the count
        let st = vst_plant_log_row(
            plant,
            0.0,
            &VstCommand::default(),
            0.0,
            row.as_mut_ptr(),
            N_SIGNALS + 1,
        );
        assert_eq!(st, VstStatus::VST_ERR_WRONG_SIZE);
        vst_plant_destroy(&mut plant);
        vst_joint_destroy(&mut joint);
    }
}
