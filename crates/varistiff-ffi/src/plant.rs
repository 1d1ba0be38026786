//! Plant handles for simulation and hardware-in-the-loop tests: the core's validated
//! `Plant` with its state, integrated exactly as `varistiff_core::sim::simulate` does it
//! (the set-point applied at the control instant, then the core's RK4 steps under the held
//! inputs, `sim::rk4_held_step`, with the dissipated energy and the input work alongside).

use crate::error::{fail, guard, Fail, VstStatus};
use crate::handle::{self, check_size, deref, deref_mut, finite, handle, null_out, publish};
use crate::joint::VstJoint;
use crate::types::{VstCommand, VstMeasurement, VstState};
use core::ffi::c_char;
use varistiff_core::dynamics::{Gravity, Inputs, ModelKind, Plant, PlantParams, State};
use varistiff_core::signals::{joint_row, JointSample, N_SIGNALS, SIGNALS};
use varistiff_core::sim::{rk4_held_step, DivergenceBounds, SimConfig};
use varistiff_core::Command;
use varistiff_core::VsaError;

/// Values of [`VstPlantConfig::model`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VstModelKind {
    /// Reduced model (6)-(7).
    VST_MODEL_REDUCED = 0,
    /// Full model (4) (the core's default, as `varistiff simulate`'s).
    VST_MODEL_FULL = 1,
}

/// Plant configuration (no dissipation, ideal adjuster, default end stop: the CLI's
/// `varistiff simulate` plant).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VstPlantConfig {
    /// Must be `sizeof(VstPlantConfig)`.
    pub struct_size: usize,
    /// A `VstModelKind` value.
    pub model: u32,
    /// Pendulum load on the link, g(q) = mass com g sin q: mass (kg, >= 0; 0 = no gravity).
    pub gravity_mass: f64,
    /// Distance of the centre of mass from the axis (m, >= 0).
    pub gravity_com: f64,
    /// Gravitational acceleration (m/s^2, >= 0).
    pub gravity_g: f64,
    /// Largest |theta|, |q| before the run counts as diverged (rad, > 0; default 1e3).
    pub max_angle: f64,
    /// Largest |dtheta|, |dq| before the run counts as diverged (rad/s, > 0; default 1e4).
    pub max_rate: f64,
}

/// A plant with its state (opaque). One thread at a time per handle.
#[repr(C)]
pub struct VstPlant {
    magic: u64,
    plant: Plant,
    bounds: DivergenceBounds,
    state: State,
    initial: (State, f64),
    t: f64,
    e_diss: f64,
    w_in: f64,
    inputs: Inputs,
}
handle!(VstPlant, 0x5653_5450_4c41_4e54, "plant");

/// Defaults: the core's model (full), no gravity, divergence bounds 1e3 rad and 1e4 rad/s.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_config_default(config: *mut VstPlantConfig) -> VstStatus {
    guard(|| unsafe {
        let b = DivergenceBounds::default();
        *deref_mut(config, "config")? = VstPlantConfig {
            struct_size: core::mem::size_of::<VstPlantConfig>(),
            model: match ModelKind::default() {
                ModelKind::Full => VstModelKind::VST_MODEL_FULL as u32,
                ModelKind::Reduced => VstModelKind::VST_MODEL_REDUCED as u32,
            },
            gravity_mass: 0.0,
            gravity_com: 0.0,
            gravity_g: 9.81,
            max_angle: b.max_angle,
            max_rate: b.max_rate,
        };
        Ok(())
    })
}

/// Creates a plant of `joint`, at rest at theta = q = 0 with sigma at the stiffest preset,
/// t = 0. Allocates.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_create(
    joint: *const VstJoint,
    config: *const VstPlantConfig,
    out: *mut *mut VstPlant,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        let j = handle::get(joint)?;
        let c = deref(config, "config")?;
        check_size::<VstPlantConfig>(c.struct_size, "VstPlantConfig")?;
        let model = match c.model {
            0 => ModelKind::Reduced,
            1 => ModelKind::Full,
            v => {
                return Err(fail!(
                    VstStatus::VST_ERR_INVALID_ARGUMENT,
                    "model = {v} is not a VstModelKind (0, 1)"
                ))
            }
        };
        let gravity = if c.gravity_mass == 0.0 {
            Gravity::None
        } else {
            Gravity::pendulum(c.gravity_mass, c.gravity_com, c.gravity_g)?
        };
        for (n, v) in [("max_angle", c.max_angle), ("max_rate", c.max_rate)] {
            if v.is_nan() || v <= 0.0 {
                return Err(fail!(
                    VstStatus::VST_ERR_OUT_OF_RANGE,
                    "{n} = {v} must be > 0"
                ));
            }
        }
        let plant = Plant::new(
            j.joint.clone(),
            PlantParams {
                gravity,
                ..PlantParams::new(model)
            },
        )?;
        let s0 = State::at_rest(0.0, 0.0, j.joint.element().sigma_stiffest());
        publish(
            out,
            VstPlant {
                magic: <VstPlant as handle::Handle>::MAGIC,
                plant,
                bounds: DivergenceBounds {
                    max_angle: c.max_angle,
                    max_rate: c.max_rate,
                },
                state: s0,
                initial: (s0, 0.0),
                t: 0.0,
                e_diss: 0.0,
                w_in: 0.0,
                inputs: Inputs {
                    tau_theta: 0.0,
                    sigma_d: s0.sigma,
                    tau_ext: 0.0,
                },
            },
        )
    })
}

/// Sets the state and the time `t` (s); the energy integrals restart at 0 and the held
/// inputs become tau_theta = 0, sigma_d = sigma, tau_ext = 0. The state must be finite,
/// sigma inside the joint's range and |phi| within the element's domain.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_set_state(
    plant: *mut VstPlant,
    state: *const VstState,
    t: f64,
) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get_mut(plant)?;
        let s: State = deref(state, "state")?.into();
        finite("t", t)?;
        for (n, v) in ["theta", "q", "sigma", "dtheta", "dq", "dsigma"]
            .iter()
            .zip(s.to_array())
        {
            finite(n, v)?;
        }
        let (lo, hi) = p.plant.joint().element().sigma_range();
        varistiff_core::error::in_range("sigma", s.sigma, lo, hi)?;
        p.state = s;
        p.initial = (s, t);
        p.restart();
        Ok(())
    })
}

impl VstPlant {
    /// The validated plant model (its state is not involved).
    pub(crate) fn model(&self) -> &Plant {
        &self.plant
    }

    fn restart(&mut self) {
        let (s, t) = self.initial;
        self.state = s;
        self.t = t;
        self.e_diss = 0.0;
        self.w_in = 0.0;
        self.inputs = Inputs {
            tau_theta: 0.0,
            sigma_d: s.sigma,
            tau_ext: 0.0,
        };
    }
}

/// Destroys the plant `*plant` and sets `*plant` to NULL (NULL: no-op).
#[no_mangle]
pub unsafe extern "C" fn vst_plant_destroy(plant: *mut *mut VstPlant) -> VstStatus {
    guard(|| unsafe { handle::destroy(plant) })
}

/// Back to the state and time of the last `vst_plant_set_state` (or of create).
#[no_mangle]
pub unsafe extern "C" fn vst_plant_reset(plant: *mut VstPlant) -> VstStatus {
    guard(|| unsafe {
        handle::get_mut(plant)?.restart();
        Ok(())
    })
}

/// The current state and time.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_get_state(
    plant: *const VstPlant,
    state: *mut VstState,
    t: *mut f64,
) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get(plant)?;
        *deref_mut(state, "state")? = (&p.state).into();
        *deref_mut(t, "t")? = p.t;
        Ok(())
    })
}

/// What an ideal sensor measures now (the simulator's measurement without noise), time
/// `t` (s) as given (the simulator uses k * control period).
#[no_mangle]
pub unsafe extern "C" fn vst_plant_measure(
    plant: *const VstPlant,
    t: f64,
    measurement: *mut VstMeasurement,
) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get(plant)?;
        let s = &p.state;
        *deref_mut(measurement, "measurement")? = VstMeasurement {
            t,
            theta: s.theta,
            dtheta: s.dtheta,
            q: s.q,
            dq: s.dq,
            sigma: s.sigma,
            dsigma: s.dsigma,
        };
        Ok(())
    })
}

/// Applies a command at a control instant: the adjuster set-point (an ideal adjuster jumps
/// to it; its potential change is booked as input work) and the inputs held until the
/// next call: tau_theta (clipped to tau_theta_max inside the model), sigma_d and the
/// external link torque `tau_ext` (N m, positive in +q).
#[no_mangle]
pub unsafe extern "C" fn vst_plant_apply_command(
    plant: *mut VstPlant,
    command: *const VstCommand,
    tau_ext: f64,
) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get_mut(plant)?;
        let c = deref(command, "command")?;
        finite("command.tau_theta", c.tau_theta)?;
        finite("command.sigma_d", c.sigma_d)?;
        finite("tau_ext", tau_ext)?;
        p.w_in += p.plant.apply_setpoint(&mut p.state, c.sigma_d);
        p.inputs = Inputs {
            tau_theta: c.tau_theta,
            sigma_d: c.sigma_d,
            tau_ext,
        };
        Ok(())
    })
}

fn diverged(e: VsaError) -> Fail {
    fail!(
        VstStatus::VST_ERR_DIVERGED,
        "the plant left its domain: {e}"
    )
}

/// Integrates `n_steps` RK4 steps of size `h` (s, > 0) under the held inputs (the
/// simulator's physics steps of one control period: h = 1/physics rate, n_steps = physics
/// rate / control rate). Stops at the first step whose result is non-finite or beyond the
/// divergence bounds (`VST_ERR_DIVERGED`), keeping the last good state. No allocation.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_step(plant: *mut VstPlant, h: f64, n_steps: u32) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get_mut(plant)?;
        if !(h > 0.0 && h.is_finite()) {
            return Err(fail!(
                VstStatus::VST_ERR_OUT_OF_RANGE,
                "h = {h} must be finite and > 0"
            ));
        }
        let mut y = [0.0; 8];
        y[..6].copy_from_slice(&p.state.to_array());
        y[6] = p.e_diss;
        y[7] = p.w_in;
        let t0 = p.t;
        for i in 0..n_steps {
            rk4_held_step(&p.plant, &p.inputs, h, &mut y).map_err(diverged)?;
            let mut s6 = [0.0; 6];
            s6.copy_from_slice(&y[..6]);
            let s = State::from_array(&s6);
            check_bounds(&s, &p.bounds)?;
            p.state = s;
            p.e_diss = y[6];
            p.w_in = y[7];
            p.t = t0 + f64::from(i + 1) * h;
        }
        Ok(())
    })
}

fn check_bounds(s: &State, b: &DivergenceBounds) -> Result<(), Fail> {
    for v in s.to_array() {
        if !v.is_finite() {
            return Err(fail!(VstStatus::VST_ERR_DIVERGED, "non-finite state {v}"));
        }
    }
    for v in [s.theta, s.q] {
        if v.abs() > b.max_angle {
            return Err(fail!(
                VstStatus::VST_ERR_DIVERGED,
                "|theta| or |q| = {v} beyond max_angle"
            ));
        }
    }
    for v in [s.dtheta, s.dq] {
        if v.abs() > b.max_rate {
            return Err(fail!(
                VstStatus::VST_ERR_DIVERGED,
                "|dtheta| or |dq| = {v} beyond max_rate"
            ));
        }
    }
    Ok(())
}

/// Writes the row the simulator logs at the control instant `t` (s, the first column;
/// the simulator uses k * control period) into `row` (`len` must be
/// `vst_signal_count()`), in the column order of `trajectory.csv` (`vst_signal_name`,
/// `vst_signal_unit`): the core's row function of its signal table, from the state, the
/// derivative under the held inputs, tau_ext, `q_d`, the command (theta_d, sigma_d, tau_d,
/// gains) and the energy integrals. Call it after `vst_plant_apply_command` with the same
/// command, as the simulator does.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_log_row(
    plant: *const VstPlant,
    t: f64,
    command: *const VstCommand,
    q_d: f64,
    row: *mut f64,
    len: usize,
) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get(plant)?;
        let cmd = deref(command, "command")?;
        if row.is_null() {
            return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "row is NULL"));
        }
        if len != N_SIGNALS {
            return Err(fail!(
                VstStatus::VST_ERR_WRONG_SIZE,
                "row length {len}, expected vst_signal_count() = {N_SIGNALS}"
            ));
        }
        let d = p.plant.derivative(&p.state, &p.inputs).map_err(diverged)?;
        let values = joint_row(&JointSample {
            t,
            plant: &p.plant,
            state: &p.state,
            derivative: &d,
            command: &Command::from(cmd),
            q_d,
            tau_ext: p.inputs.tau_ext,
            e_diss: p.e_diss,
            w_in: p.w_in,
        });
        core::ptr::copy_nonoverlapping(values.as_ptr(), row, N_SIGNALS);
        Ok(())
    })
}

/// Number of logged signals: the length of `vst_plant_log_row`'s row, the columns of
/// `trajectory.csv` (the core's signal table, `crates/varistiff-core/src/signals.rs`).
#[no_mangle]
pub extern "C" fn vst_signal_count() -> usize {
    N_SIGNALS
}

/// Static NUL-terminated name of signal `i` (the `trajectory.csv` column), NULL when
/// `i >= vst_signal_count()`.
#[no_mangle]
pub extern "C" fn vst_signal_name(i: usize) -> *const c_char {
    SIGNALS
        .get(i)
        .map_or(core::ptr::null(), |s| s.c_name.as_ptr())
}

/// Static NUL-terminated unit of signal `i` (SI; "-" for a ratio or a flag; sigma's is
/// "m or rad", the element's), NULL when `i >= vst_signal_count()`.
#[no_mangle]
pub extern "C" fn vst_signal_unit(i: usize) -> *const c_char {
    SIGNALS
        .get(i)
        .map_or(core::ptr::null(), |s| s.c_unit.as_ptr())
}

/// Static NUL-terminated one-line description of signal `i`, NULL when
/// `i >= vst_signal_count()`.
#[no_mangle]
pub extern "C" fn vst_signal_description(i: usize) -> *const c_char {
    SIGNALS
        .get(i)
        .map_or(core::ptr::null(), |s| s.c_description.as_ptr())
}

/// The simulator's timing for a run of `duration` (s, >= 0) at `control_dt` and
/// `physics_dt` (s, > 0; control_dt an integer multiple): physics steps per control period
/// `*n_sub` and control periods `*n_periods` (the run has n_periods + 1 control instants,
/// k * control_dt for k = 0..=n_periods), exactly as `varistiff simulate` computes them.
#[no_mangle]
pub unsafe extern "C" fn vst_sim_timing(
    control_dt: f64,
    physics_dt: f64,
    duration: f64,
    n_sub: *mut u32,
    n_periods: *mut u32,
) -> VstStatus {
    guard(|| unsafe {
        let cfg = SimConfig {
            control_dt,
            physics_dt,
            duration,
            ..SimConfig::default()
        };
        let (sub, periods) = cfg.validate()?;
        let sub = u32::try_from(sub).map_err(|_| {
            fail!(
                VstStatus::VST_ERR_OUT_OF_RANGE,
                "physics steps per period {sub} > 2^32"
            )
        })?;
        let periods = u32::try_from(periods).map_err(|_| {
            fail!(
                VstStatus::VST_ERR_OUT_OF_RANGE,
                "control periods {periods} > 2^32"
            )
        })?;
        *deref_mut(n_sub, "n_sub")? = sub;
        *deref_mut(n_periods, "n_periods")? = periods;
        Ok(())
    })
}
