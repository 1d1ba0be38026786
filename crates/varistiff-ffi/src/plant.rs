//! Plant handles for simulation and hardware-in-the-loop tests: the core's
//! `sim::JointStepper` (the stepped plant of Python's `vs.Plant`: state, clock, energy
//! integrals, end-stop count, integrators), driven as `varistiff_core::sim::simulate`
//! drives it (the set-point applied at the control instant, then the physics steps under
//! the held inputs, RK4, semi-implicit Euler or the adaptive Dormand-Prince pair).

use crate::error::{fail, guard, Fail, VstStatus};
use crate::handle::{self, deref, deref_mut, finite, handle, null_out, publish};
use crate::joint::VstJoint;
use crate::types::{VstCommand, VstMeasurement, VstState};
use core::ffi::c_char;
use varistiff_core::dynamics::{Gravity, ModelKind, Plant, PlantParams, State};
use varistiff_core::signals::{joint_row, JointSample, N_SIGNALS, SIGNALS};
use varistiff_core::sim::{
    DivergenceBounds, ExternalTorque, Integrator, JointStepper, Reference, Scenario, SimConfig,
    Tolerance,
};
use varistiff_core::Command;

/// Values of [`VstPlantConfig::model`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VstModelKind {
    /// Reduced model (6)-(7).
    VST_MODEL_REDUCED = 0,
    /// Full model (4) (the core's default, as `varistiff simulate`'s).
    VST_MODEL_FULL = 1,
}

/// Values of [`VstPlantConfig::integrator`] (since ABI 0.3): the core's integrators
/// (`sim::Integrator`), numbered as `vst_robot_plant_create`'s `integrator`.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VstIntegrator {
    /// Classical 4th-order Runge-Kutta, `n_steps` steps of `h` per `vst_plant_step` (the
    /// core's default).
    VST_INTEGRATOR_RK4 = 0,
    /// Semi-implicit (symplectic) Euler, `n_steps` steps of `h`: first order.
    VST_INTEGRATOR_SEMI_IMPLICIT_EULER = 1,
    /// Error-controlled Dormand-Prince 5(4) at `rtol`, `atol`: one `vst_plant_step` is one
    /// held period of `n_steps * h` s, its steps chosen by the error estimate (landing on the
    /// period's end; end-stop contacts located as events); bit-identical to
    /// `varistiff simulate --integrator adaptive` (docs/performance.md, "Error-controlled
    /// integration").
    VST_INTEGRATOR_ADAPTIVE = 2,
}

/// Plant configuration (no dissipation, ideal adjuster, default end stop: the CLI's
/// `varistiff simulate` plant).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VstPlantConfig {
    /// Must be `sizeof(VstPlantConfig)` (or 56, the size of ABI 0.2's struct, which ended
    /// at `max_rate`: the fields after it then take their defaults).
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
    /// A `VstIntegrator` value (since ABI 0.3; default: the core's, RK4).
    pub integrator: u32,
    /// Relative tolerance of the adaptive integrator (-, in [1e-13, 0.1]; default: the
    /// core's, 1e-6). Checked whatever the integrator, as the Python settings' are.
    pub rtol: f64,
    /// Absolute tolerance of the adaptive integrator (rad, rad/s, J; in [1e-15, 1];
    /// default: the core's, 1e-8). Checked whatever the integrator.
    pub atol: f64,
}

/// ABI 0.2's `VstPlantConfig`: the prefix of today's up to `max_rate`, accepted by
/// `vst_plant_create` (its `struct_size`, 56) so that callers built against 0.2 keep working.
#[repr(C)]
#[derive(Clone, Copy)]
struct VstPlantConfigV02 {
    struct_size: usize,
    model: u32,
    gravity_mass: f64,
    gravity_com: f64,
    gravity_g: f64,
    max_angle: f64,
    max_rate: f64,
}

/// `struct_size` of ABI 0.2's `VstPlantConfig`.
const VST_PLANT_CONFIG_SIZE_V02: usize = core::mem::size_of::<VstPlantConfigV02>();
// the size the header of 0.2 gave (the documented value)
const _: () = assert!(VST_PLANT_CONFIG_SIZE_V02 == 56);

/// A plant with its state (opaque): the core's stepped joint plant. One thread at a time
/// per handle.
#[repr(C)]
pub struct VstPlant {
    magic: u64,
    stepper: JointStepper,
}
handle!(VstPlant, 0x5653_5450_4c41_4e54, "plant");

/// The `VstIntegrator` value and the tolerances of a core integrator (the fixed-step ones
/// with the core's default tolerances).
pub(crate) fn integrator_value(i: Integrator) -> (u32, Tolerance) {
    match i {
        Integrator::Rk4 => (
            VstIntegrator::VST_INTEGRATOR_RK4 as u32,
            Tolerance::default(),
        ),
        Integrator::SemiImplicitEuler => (
            VstIntegrator::VST_INTEGRATOR_SEMI_IMPLICIT_EULER as u32,
            Tolerance::default(),
        ),
        Integrator::Adaptive(tol) => (VstIntegrator::VST_INTEGRATOR_ADAPTIVE as u32, tol),
    }
}

/// The core integrator of a `VstIntegrator` value with the tolerances `tol` (validated
/// whatever the integrator).
pub(crate) fn integrator_of(v: u32, tol: Tolerance) -> Result<Integrator, Fail> {
    tol.validate()?;
    Ok(match v {
        0 => Integrator::Rk4,
        1 => Integrator::SemiImplicitEuler,
        2 => Integrator::Adaptive(tol),
        v => {
            return Err(fail!(
                VstStatus::VST_ERR_INVALID_ARGUMENT,
                "integrator = {v} is not a VstIntegrator (0 RK4, 1 semi-implicit Euler, 2 adaptive)"
            ))
        }
    })
}

/// The defaults (the core's `SimConfig::default()`, `ModelKind::default()`).
fn default_config() -> VstPlantConfig {
    let d = SimConfig::default();
    let (integrator, tol) = integrator_value(d.integrator);
    VstPlantConfig {
        struct_size: core::mem::size_of::<VstPlantConfig>(),
        model: match ModelKind::default() {
            ModelKind::Full => VstModelKind::VST_MODEL_FULL as u32,
            ModelKind::Reduced => VstModelKind::VST_MODEL_REDUCED as u32,
        },
        gravity_mass: 0.0,
        gravity_com: 0.0,
        gravity_g: 9.81,
        max_angle: d.bounds.max_angle,
        max_rate: d.bounds.max_rate,
        integrator,
        rtol: tol.rtol,
        atol: tol.atol,
    }
}

/// The caller's configuration: today's struct, or ABI 0.2's (by its `struct_size`) with
/// the fields it lacks at their defaults.
unsafe fn read_config(config: *const VstPlantConfig) -> Result<VstPlantConfig, Fail> {
    if config.is_null() {
        return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "config is NULL"));
    }
    // SAFETY: non-null; every layout begins with `struct_size` (a usize).
    let size = unsafe { *config.cast::<usize>() };
    let want = core::mem::size_of::<VstPlantConfig>();
    if size == want {
        // SAFETY: the caller declares the whole struct.
        return Ok(unsafe { *config });
    }
    if size == VST_PLANT_CONFIG_SIZE_V02 {
        // SAFETY: the caller declares 0.2's struct, the prefix of today's.
        let o = unsafe { *config.cast::<VstPlantConfigV02>() };
        return Ok(VstPlantConfig {
            struct_size: want,
            model: o.model,
            gravity_mass: o.gravity_mass,
            gravity_com: o.gravity_com,
            gravity_g: o.gravity_g,
            max_angle: o.max_angle,
            max_rate: o.max_rate,
            ..default_config()
        });
    }
    Err(fail!(
        VstStatus::VST_ERR_WRONG_SIZE,
        "VstPlantConfig.struct_size = {size}, expected {want} (or {VST_PLANT_CONFIG_SIZE_V02}, \
         ABI 0.2's; header and library differ?)"
    ))
}

/// Defaults: the core's model (full) and integrator (RK4) with the adaptive integrator's
/// default tolerances (rtol 1e-6, atol 1e-8), no gravity, divergence bounds 1e3 rad and
/// 1e4 rad/s.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_config_default(config: *mut VstPlantConfig) -> VstStatus {
    guard(|| unsafe {
        *deref_mut(config, "config")? = default_config();
        Ok(())
    })
}

/// Creates a plant of `joint`, at rest at theta = q = 0 with sigma at the stiffest preset,
/// t = 0. `config->struct_size` must be `sizeof(VstPlantConfig)` (or ABI 0.2's size:
/// `integrator`, `rtol`, `atol` then take their defaults). A bad `model` or `integrator`
/// is `VST_ERR_INVALID_ARGUMENT`; `rtol`, `atol` NaN or infinite `VST_ERR_NON_FINITE`,
/// outside their ranges (or `max_angle`, `max_rate` <= 0) `VST_ERR_OUT_OF_RANGE`.
/// Allocates.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_create(
    joint: *const VstJoint,
    config: *const VstPlantConfig,
    out: *mut *mut VstPlant,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        let j = handle::get(joint)?;
        let c = read_config(config)?;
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
        let integrator = integrator_of(
            c.integrator,
            Tolerance {
                rtol: c.rtol,
                atol: c.atol,
            },
        )?;
        let plant = Plant::new(
            j.joint.clone(),
            PlantParams {
                gravity,
                ..PlantParams::new(model)
            },
        )?;
        let scenario = Scenario {
            initial: State::at_rest(0.0, 0.0, j.joint.element().sigma_stiffest()),
            reference: Reference::Hold { q: 0.0 },
            // tau_ext comes with each command (vst_plant_apply_command)
            disturbance: ExternalTorque::None,
        };
        // the physics step is each vst_plant_step's h; the config's only passes validation
        let config = SimConfig {
            integrator,
            bounds: DivergenceBounds {
                max_angle: c.max_angle,
                max_rate: c.max_rate,
            },
            ..SimConfig::default()
        };
        let stepper = JointStepper::new(plant, &scenario, &config)?;
        publish(
            out,
            VstPlant {
                magic: <VstPlant as handle::Handle>::MAGIC,
                stepper,
            },
        )
    })
}

/// Sets the state and the time `t` (s); the energy integrals, the end-stop count and the
/// adaptive integrator's step-size memory restart and the held inputs become
/// tau_theta = 0, sigma_d = sigma, tau_ext = 0. The state must be finite, sigma inside the
/// joint's range and |phi| within the element's deflection limit (`VST_ERR_OUT_OF_RANGE`).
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
        let (lo, hi) = p.stepper.plant().joint().element().sigma_range();
        varistiff_core::error::in_range("sigma", s.sigma, lo, hi)?;
        p.stepper.reset_at(Some(s), None, t)?;
        Ok(())
    })
}

impl VstPlant {
    /// The validated plant model (its state is not involved).
    pub(crate) fn model(&self) -> &Plant {
        self.stepper.plant()
    }
}

/// Destroys the plant `*plant` and sets `*plant` to NULL (NULL: no-op).
#[no_mangle]
pub unsafe extern "C" fn vst_plant_destroy(plant: *mut *mut VstPlant) -> VstStatus {
    guard(|| unsafe { handle::destroy(plant) })
}

/// Back to the state and time of the last `vst_plant_set_state` (or of create), as
/// `vst_plant_set_state` restarts.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_reset(plant: *mut VstPlant) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get_mut(plant)?;
        let t0 = p.stepper.start_time();
        p.stepper.reset_at(None, None, t0)?;
        Ok(())
    })
}

/// The current state and time: the simulator's clock, t_0 + k T after k steps of the
/// same period T = n_steps h since `vst_plant_set_state(.., t_0)` (a new period starts a
/// new count from the time reached).
#[no_mangle]
pub unsafe extern "C" fn vst_plant_get_state(
    plant: *const VstPlant,
    state: *mut VstState,
    t: *mut f64,
) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get(plant)?;
        *deref_mut(state, "state")? = p.stepper.state().into();
        *deref_mut(t, "t")? = p.stepper.time();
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
        let s = p.stepper.state();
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
        p.stepper.apply(c.tau_theta, c.sigma_d, Some(tau_ext))?;
        Ok(())
    })
}

/// Integrates one held period of `n_steps * h` s under the held inputs (the simulator's
/// physics steps of one control period: h = 1/physics rate, n_steps = physics rate /
/// control rate), `h` s finite and > 0 (`VST_ERR_OUT_OF_RANGE`). RK4 and semi-implicit
/// Euler take `n_steps` steps of `h`; the adaptive integrator steps the period as the
/// simulator's control period (at most 100000 steps of `h`, else `VST_ERR_INVALID_ARGUMENT`).
/// `n_steps` = 0 does nothing. Stops at the first step whose result is non-finite or beyond
/// the divergence bounds (`VST_ERR_DIVERGED`), keeping the last good state and energies
/// (the adaptive pair: the accepted step that crossed a bound, as the core's stepper keeps
/// it); the time then stays at the start of the period. No allocation.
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
        p.stepper
            .integrate(h, n_steps as usize)
            .map_err(|e| Fail::with_message(e, p.stepper.failure(&e)))
    })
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
        let st = &p.stepper;
        let d = st
            .plant()
            .derivative(st.state(), st.inputs())
            .map_err(|e| {
                fail!(
                    VstStatus::VST_ERR_DIVERGED,
                    "the plant left its domain: {e}"
                )
            })?;
        let (e_diss, w_in) = st.energies();
        let values = joint_row(&JointSample {
            t,
            plant: st.plant(),
            state: st.state(),
            derivative: &d,
            command: &Command::from(cmd),
            q_d,
            tau_ext: st.inputs().tau_ext,
            e_diss,
            w_in,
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

/// The core's default control period `*control_dt` and physics step `*physics_dt` (s):
/// the rates of `varistiff simulate`, Python's `simulate` and `VstPlantConfig`'s runs.
/// Either pointer may be NULL.
#[no_mangle]
pub unsafe extern "C" fn vst_sim_defaults(control_dt: *mut f64, physics_dt: *mut f64) -> VstStatus {
    guard(|| unsafe {
        let d = SimConfig::default();
        if let Some(c) = control_dt.as_mut() {
            *c = d.control_dt;
        }
        if let Some(p) = physics_dt.as_mut() {
            *p = d.physics_dt;
        }
        Ok(())
    })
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
