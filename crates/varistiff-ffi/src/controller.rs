//! Controller handles: any built-in controller from the core's controller spec
//! (`vst_controller_create_from_spec`, the Python API's controllers), and the
//! real-time configurations of the scheduled state feedback (12) and the motor PD baseline.
//! Create allocates (it copies the joint); step, reset and destroy's checks do not allocate.

use crate::error::{fail, guard, Fail, VstStatus};
use crate::handle::{self, check_size, deref, deref_mut, finite, handle, null_out, publish};
use crate::joint::VstJoint;
use crate::types::{VstCommand, VstGains, VstMeasurement, VstReferenceSample};
use core::ffi::c_char;
use varistiff_core::control::robust::{
    floor_frequency, robust_bounds, stiffest_k_phi, RobustDesign, ROBUST_RATIOS,
};
use varistiff_core::control::{
    gains_at, Budget, ControllerConfig, Design, FeedForward, GainBounds, GainScheduler, Gravity,
    GravityCompensation, MotorPd, PoleTargets, ScheduleOn, StateFeedbackController, StiffnessMode,
    DEFAULT_EVAL_BUDGET,
};

use crate::spec_text;
use varistiff_core::delay::Delayed;
use varistiff_core::spec::{AnyController, ControllerSpec, DesignSpec};
use varistiff_core::{Command, Controller, Measurement, ReferenceSample};

/// Values of [`VstControllerConfig::feed_forward`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VstFeedForward {
    /// (12) with feed-forward (11) and desired torque (13); theta_d = q_d + phi_d.
    VST_FEED_FORWARD_FULL = 0,
    /// Feedback only, motor reference (18).
    VST_FEED_FORWARD_NONE = 1,
}

/// Values of [`VstControllerConfig::gravity_compensation`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VstGravityCompensation {
    /// g(q_d).
    VST_GRAVITY_DESIRED = 0,
    /// g(q) at the measured link angle (needed when k_tot -> 0).
    VST_GRAVITY_ONLINE = 1,
}

/// Values of [`VstControllerConfig::schedule_on`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VstScheduleOn {
    /// k_phi at the measured deflection and preset.
    VST_SCHEDULE_MEASURED = 0,
    /// k_phi at the nominal (phi_d, sigma_d).
    VST_SCHEDULE_NOMINAL = 1,
}

/// Values of [`VstControllerConfig::design`] (docs/control.md, Sec. 9; a spec's `design`
/// is its name, `"paper"` or `"robust"`).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VstDesign {
    /// The paper's design of (12): the targets (14) at ratios of the link frequency.
    VST_DESIGN_PAPER = 0,
    /// The robust design: a bandwidth floor at the stiffest preset's link frequency (with
    /// `ratio` and `gains_min` as set: the default fills in (0.9, 1.5) and ks free in sign).
    VST_DESIGN_ROBUST = 1,
}

/// The core's design of a `VstDesign` value.
pub(crate) fn design(v: u32) -> Result<Design, Fail> {
    match v {
        0 => Ok(Design::Paper),
        1 => Ok(Design::Robust),
        v => Err(fail!(
            VstStatus::VST_ERR_INVALID_ARGUMENT,
            "design = {v} is not a VstDesign (0, 1)"
        )),
    }
}

/// Configuration of the state-feedback controllers. Fill it with
/// `vst_controller_config_default`, then change what you need.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VstControllerConfig {
    /// Must be `sizeof(VstControllerConfig)`.
    pub struct_size: usize,
    /// Fixed adjuster set-point sigma_d (sigma unit, inside the joint's range); used when
    /// `k_tot` is 0.
    pub sigma: f64,
    /// Desired total stiffness k_tot (15) (N m/rad, > 0), or 0 for the fixed preset.
    pub k_tot: f64,
    /// Mechanical over total stiffness k_phi_d / k_tot (> 1) in the stiffness mode.
    pub mech_ratio: f64,
    /// A `VstFeedForward` value.
    pub feed_forward: u32,
    /// A `VstGravityCompensation` value.
    pub gravity_compensation: u32,
    /// A `VstScheduleOn` value.
    pub schedule_on: u32,
    /// The controller's gravity model m g l (N m, >= 0; 0: no gravity), g(q) = mgl sin q.
    pub mgl: f64,
    /// Intrinsic spring damping d assumed in the linearisation (N m s/rad, >= 0).
    pub damping: f64,
    /// Target damping ratios of the two closed-loop pole pairs (in (0, 10]).
    pub xi: [f64; 2],
    /// Pole-pair frequencies over the link frequency sqrt((k_phi + dg/dq)/J_q), in
    /// [1e-3, 1e3].
    pub ratio: [f64; 2],
    /// Lower gain bounds of (14) (finite or -inf).
    pub gains_min: VstGains,
    /// Upper gain bounds of (14) (finite or +inf).
    pub gains_max: VstGains,
    /// Work budget of one scheduling step in damping evaluations (quartic root solves),
    /// 8 to 100000; 0 selects the unbounded multi-start optimiser of the Python API.
    pub eval_budget: u32,
    /// Iterations per start of the unbounded optimiser (1 to 1000; it is what the Python
    /// API uses, 40), also the iteration cap of the bounded one.
    pub max_iter: u32,
    /// A `VstDesign` value: the bandwidth floor of the robust design on or off (default
    /// robust, the core's, since ABI 0.2; `vst_controller_config_design` fills in a
    /// design's ratios and bounds too).
    pub design: u32,
    /// Integral action of the robust design on the link error: the integral pole over the
    /// slower target frequency (dimensionless, 0 to 100; 0: none, the default).
    pub integral_ratio: f64,
}

enum Inner {
    StateFeedback(Box<StateFeedbackController>),
    MotorPd(Box<MotorPd>),
    /// Built by the core's one factory from a spec.
    Spec(Box<Delayed<AnyController>>),
}

/// A controller (opaque). One thread at a time per handle.
#[repr(C)]
pub struct VstController {
    magic: u64,
    inner: Inner,
}
handle!(VstController, 0x5653_5443_5452_4c52, "controller");

fn new_handle(inner: Inner) -> VstController {
    VstController {
        magic: <VstController as handle::Handle>::MAGIC,
        inner,
    }
}

/// Defaults of the CLI's `--controller state-feedback` for `joint`: sigma at the stiffest
/// preset, no total stiffness, full feed-forward, gravity at q_d, scheduled on the measured
/// stiffness, no gravity model, no damping, xi = 1/sqrt(2), the bounded scheduler with its
/// default budget, 40 iterations, and the core's default design (`DesignSpec::default()`,
/// the robust one since ABI 0.2, as Python and the CLI; before, the paper's): its ratios and
/// bounds as `vst_controller_config_design` fills them in.
#[no_mangle]
pub unsafe extern "C" fn vst_controller_config_default(
    joint: *const VstJoint,
    config: *mut VstControllerConfig,
) -> VstStatus {
    let design = match DesignSpec::default() {
        DesignSpec::Paper => VstDesign::VST_DESIGN_PAPER,
        DesignSpec::Robust => VstDesign::VST_DESIGN_ROBUST,
    };
    unsafe { vst_controller_config_design(joint, design as u32, config) }
}

/// The defaults of `vst_controller_config_default` for `design` (a `VstDesign` value):
/// the paper's, or the robust design of the CLI's `--design robust` (docs/control.md
/// Sec. 9): ratios (0.9, 1.5), ks free in sign (gains_min.ks = -inf), the bandwidth floor
/// at the stiffest preset's link frequency, no integral action.
#[no_mangle]
pub unsafe extern "C" fn vst_controller_config_design(
    joint: *const VstJoint,
    design: u32,
    config: *mut VstControllerConfig,
) -> VstStatus {
    guard(|| unsafe {
        let j = handle::get(joint)?;
        let out = deref_mut(config, "config")?;
        let robust = self::design(design)? == Design::Robust;
        let t = PoleTargets::default();
        let b = if robust {
            robust_bounds()?
        } else {
            GainBounds::default()
        };
        *out = VstControllerConfig {
            struct_size: core::mem::size_of::<VstControllerConfig>(),
            sigma: j.joint.element().sigma_stiffest(),
            k_tot: 0.0,
            mech_ratio: 3.0,
            feed_forward: VstFeedForward::VST_FEED_FORWARD_FULL as u32,
            gravity_compensation: VstGravityCompensation::VST_GRAVITY_DESIRED as u32,
            schedule_on: VstScheduleOn::VST_SCHEDULE_MEASURED as u32,
            mgl: 0.0,
            damping: 0.0,
            xi: t.xi(),
            ratio: if robust { ROBUST_RATIOS } else { t.ratio() },
            gains_min: b.min().into(),
            gains_max: b.max().into(),
            eval_budget: DEFAULT_EVAL_BUDGET,
            max_iter: 40,
            design,
            integral_ratio: 0.0,
        };
        Ok(())
    })
}

fn gravity(mgl: f64) -> Result<Gravity, Fail> {
    if mgl == 0.0 {
        Ok(Gravity::none())
    } else {
        Ok(Gravity::new(mgl)?)
    }
}

fn targets(c: &VstControllerConfig) -> Result<PoleTargets, Fail> {
    Ok(PoleTargets::new(c.xi, c.ratio)?)
}

fn core_config(
    j: &VstJoint,
    c: &VstControllerConfig,
) -> Result<(ControllerConfig, GainScheduler), Fail> {
    let mut cfg = ControllerConfig::fixed_preset(c.sigma);
    if c.k_tot != 0.0 {
        cfg.stiffness = StiffnessMode::TotalStiffness {
            k_tot: c.k_tot,
            mech_ratio: c.mech_ratio,
        };
    }
    cfg.feed_forward = match c.feed_forward {
        0 => FeedForward::Full,
        1 => FeedForward::None,
        v => {
            return Err(fail!(
                VstStatus::VST_ERR_INVALID_ARGUMENT,
                "feed_forward = {v} is not a VstFeedForward (0, 1)"
            ))
        }
    };
    cfg.gravity = match c.gravity_compensation {
        0 => GravityCompensation::Desired,
        1 => GravityCompensation::Online,
        v => {
            return Err(fail!(
                VstStatus::VST_ERR_INVALID_ARGUMENT,
                "gravity_compensation = {v} is not a VstGravityCompensation (0, 1)"
            ))
        }
    };
    cfg.schedule_on = match c.schedule_on {
        0 => ScheduleOn::Measured,
        1 => ScheduleOn::Nominal,
        v => {
            return Err(fail!(
                VstStatus::VST_ERR_INVALID_ARGUMENT,
                "schedule_on = {v} is not a VstScheduleOn (0, 1)"
            ))
        }
    };
    cfg.damping = c.damping;
    finite("integral_ratio", c.integral_ratio)?;
    let robust = design(c.design)? == Design::Robust;
    if !robust && c.integral_ratio != 0.0 {
        return Err(fail!(
            VstStatus::VST_ERR_INVALID_ARGUMENT,
            "integral_ratio = {} needs design = VST_DESIGN_ROBUST",
            c.integral_ratio
        ));
    }
    let bounds = GainBounds::new((&c.gains_min).into(), (&c.gains_max).into())?;
    let budget = if c.eval_budget == 0 {
        Budget::Unbounded
    } else {
        Budget::Evaluations(c.eval_budget)
    };
    let scheduler = GainScheduler::new(bounds, targets(c)?, c.max_iter)?.with_budget(budget)?;
    if robust {
        // as the core's spec (`ControllerSpec::build`): the floor at the stiffest preset
        let k_stiff = stiffest_k_phi(j.joint.element());
        cfg.robust = RobustDesign {
            w_floor: floor_frequency(k_stiff, j.joint.inertias().j_q),
            integral_ratio: c.integral_ratio,
        };
    }
    Ok((cfg, scheduler))
}

fn state_feedback(joint: &VstJoint, c: &VstControllerConfig) -> Result<VstController, Fail> {
    check_size::<VstControllerConfig>(c.struct_size, "VstControllerConfig")?;
    let (cfg, scheduler) = core_config(joint, c)?;
    let ctrl = StateFeedbackController::new(joint.joint.clone(), gravity(c.mgl)?, scheduler, cfg)?;
    // the bounded scheduler's cold steps start from a table built here (docs/embedding.md)
    let ctrl = ctrl.with_start_table()?;
    Ok(new_handle(Inner::StateFeedback(Box::new(ctrl))))
}

/// Creates the paper's gain-scheduled state-feedback controller (12) for `joint` with
/// `config`. Allocates.
#[no_mangle]
pub unsafe extern "C" fn vst_controller_create_state_feedback(
    joint: *const VstJoint,
    config: *const VstControllerConfig,
    out: *mut *mut VstController,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        let j = handle::get(joint)?;
        let c = deref(config, "config")?;
        publish(out, state_feedback(j, c)?)
    })
}

/// Creates any built-in controller from the NUL-terminated TOML text `spec`: the core's
/// controller spec, the `[controller]` table of a joint file and the Python API's
/// `ControllerSpec` (docs/control.md), e.g. `kind = "pd"\nkp = 800.0`. Every key is optional
/// and takes the core's default, so `""` is the core's default controller (the robust
/// scheduled state feedback (12) at the stiffest preset). `mgl` (N m) is the controller's
/// gravity model when the spec gives none (0: none). `control_dt` (s, > 0) is the period the
/// caller steps at, used by the sampling-aware design (`sampling_aware = true`). A new
/// controller kind of the core needs no C change. Its steps are those of the core's
/// controller, bit for bit (the Python API's unbounded gain optimiser, not the real-time
/// budget of `VstControllerConfig`). A syntax error, an unknown key or kind, or a wrong type
/// is `VST_ERR_INVALID_ARGUMENT` naming it; a value out of range the core's typed error.
/// Allocates.
#[no_mangle]
pub unsafe extern "C" fn vst_controller_create_from_spec(
    joint: *const VstJoint,
    spec: *const c_char,
    mgl: f64,
    control_dt: f64,
    out: *mut *mut VstController,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        let j = handle::get(joint)?;
        let text = spec_text::text(spec, "spec")?;
        let spec: ControllerSpec = spec_text::typed(
            spec_text::table(text, "controller spec")?,
            "controller spec",
        )?;
        finite("mgl", mgl)?;
        if !(control_dt.is_finite() && control_dt > 0.0) {
            return Err(fail!(
                VstStatus::VST_ERR_OUT_OF_RANGE,
                "control_dt = {control_dt} s must be finite and > 0"
            ));
        }
        let c = spec.build_at_period(&j.joint, mgl, control_dt)?;
        publish(out, new_handle(Inner::Spec(Box::new(c))))
    })
}

/// The closed-form gains of (12) at one operating point, stiffness `k_phi` (N m/rad, > 0)
/// and gravity stiffness `dg_dq` (N m/rad), with the pole targets of `config` and no gain
/// bounds (what a held-gain controller holds; e.g. a reference for bounds).
#[no_mangle]
pub unsafe extern "C" fn vst_design_gains_at(
    joint: *const VstJoint,
    config: *const VstControllerConfig,
    k_phi: f64,
    dg_dq: f64,
    gains: *mut VstGains,
) -> VstStatus {
    guard(|| unsafe {
        let j = handle::get(joint)?;
        let c = deref(config, "config")?;
        check_size::<VstControllerConfig>(c.struct_size, "VstControllerConfig")?;
        let out = deref_mut(gains, "gains")?;
        *out = gains_at(&j.joint, k_phi, dg_dq, &targets(c)?)?.into();
        Ok(())
    })
}

/// Creates the motor PD baseline (paper Fig. 14): `kp` (N m/rad, >= 0), `kd` (N m s/rad,
/// >= 0), fixed preset `sigma`, gravity model `mgl` (N m, 0: none). Allocates.
#[no_mangle]
pub unsafe extern "C" fn vst_controller_create_pd(
    joint: *const VstJoint,
    mgl: f64,
    kp: f64,
    kd: f64,
    sigma: f64,
    out: *mut *mut VstController,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        let j = handle::get(joint)?;
        let pd = MotorPd::new(j.joint.clone(), gravity(mgl)?, kp, kd, sigma)?;
        publish(out, new_handle(Inner::MotorPd(Box::new(pd))))
    })
}

fn check_measurement(m: &VstMeasurement) -> Result<(), Fail> {
    for (n, v) in [
        ("measurement.t", m.t),
        ("measurement.theta", m.theta),
        ("measurement.dtheta", m.dtheta),
        ("measurement.q", m.q),
        ("measurement.dq", m.dq),
        ("measurement.sigma", m.sigma),
        ("measurement.dsigma", m.dsigma),
    ] {
        finite(n, v)?;
    }
    Ok(())
}

fn check_reference(r: &VstReferenceSample) -> Result<(), Fail> {
    for (n, v) in [
        ("reference.q", r.q),
        ("reference.dq", r.dq),
        ("reference.ddq", r.ddq),
        ("reference.d3q", r.d3q),
        ("reference.d4q", r.d4q),
    ] {
        finite(n, v)?;
    }
    Ok(())
}

/// One control step: the command for the period starting at `measurement->t`, written to
/// `*command` only on success. Does not allocate, lock or make system calls; bounded time
/// (see docs/embedding.md). On error `*command` is unchanged: hold the previous command or
/// go to a safe state.
#[no_mangle]
pub unsafe extern "C" fn vst_controller_step(
    controller: *mut VstController,
    measurement: *const VstMeasurement,
    reference: *const VstReferenceSample,
    command: *mut VstCommand,
) -> VstStatus {
    guard(|| unsafe {
        let c = handle::get_mut(controller)?;
        let m = deref(measurement, "measurement")?;
        let r = deref(reference, "reference")?;
        let out = deref_mut(command, "command")?;
        check_measurement(m)?;
        check_reference(r)?;
        let (m, r): (Measurement, ReferenceSample) = (m.into(), r.into());
        let cmd: Command = match &mut c.inner {
            Inner::StateFeedback(s) => s.step(&m, &r)?,
            Inner::MotorPd(p) => p.step(&m, &r)?,
            Inner::Spec(c) => c.step(&m, &r)?,
        };
        *out = (&cmd).into();
        Ok(())
    })
}

/// Clears the controller's internal state (warm start, memo) before a new run.
#[no_mangle]
pub unsafe extern "C" fn vst_controller_reset(controller: *mut VstController) -> VstStatus {
    guard(|| unsafe {
        let c = handle::get_mut(controller)?;
        match &mut c.inner {
            Inner::StateFeedback(s) => s.reset(),
            Inner::MotorPd(p) => p.reset(),
            Inner::Spec(c) => c.reset(),
        }
        Ok(())
    })
}

/// Destroys the controller `*controller` and sets `*controller` to NULL (NULL: no-op).
#[no_mangle]
pub unsafe extern "C" fn vst_controller_destroy(controller: *mut *mut VstController) -> VstStatus {
    guard(|| unsafe { handle::destroy(controller) })
}
