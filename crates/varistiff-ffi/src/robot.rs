//! Robot handles: a URDF's links with one VSA joint each, its controllers (any kind of the
//! core's robot controller spec: the paper's (12) decentralised or modal, the baselines)
//! and the robot as a plant.
//! Arrays cross as pointer + length (n = the robot's joints, 6 n for a state); create
//! allocates, step and advance do not.

use core::ffi::{c_char, CStr};

use crate::error::{fail, guard, Fail, VstStatus};
use crate::handle::{self, check_size, deref, deref_mut, finite, handle, null_out, publish};
use crate::joint::VstJoint;
use crate::plant::VstModelKind;
use crate::spec_text;
use crate::types::VstReferenceSample;
use varistiff_core::dynamics::{ModelKind, PlantParams};
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::robot::{
    RigidTerms, Robot, RobotCommand, RobotController, RobotMeasurement, RobotStepper,
};
use varistiff_core::sim::{SimConfig, Tolerance};
use varistiff_core::spec::RobotControllerSpec;
use varistiff_core::ReferenceSample;

/// A robot model (opaque): the rigid links of a URDF and one joint per actuated joint.
#[repr(C)]
pub struct VstRobot {
    magic: u64,
    robot: Robot,
}
handle!(VstRobot, 0x5653_5452_4f42_4f54, "robot");

impl VstRobot {
    /// The robot model (for the other handles built from it).
    pub(crate) fn robot(&self) -> &Robot {
        &self.robot
    }
}

/// What a robot controller measures, per joint (arrays of `n` values). Units as in
/// `VstMeasurement`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct VstRobotMeasurement {
    /// Must be `sizeof(VstRobotMeasurement)`.
    pub struct_size: usize,
    /// Number of joints of every array (must equal the robot's).
    pub n: usize,
    /// Time (s).
    pub t: f64,
    /// Motor positions theta (rad, link side of the gears).
    pub theta: *const f64,
    /// Motor velocities (rad/s).
    pub dtheta: *const f64,
    /// Link positions q (rad).
    pub q: *const f64,
    /// Link velocities (rad/s).
    pub dq: *const f64,
    /// Adjuster positions sigma (element units).
    pub sigma: *const f64,
}

/// Where a robot controller writes its command, per joint (arrays of `n` values, written
/// only on success). `theta_d` and `tau_d` may be NULL when not wanted.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct VstRobotCommand {
    /// Must be `sizeof(VstRobotCommand)`.
    pub struct_size: usize,
    /// Number of joints of every array (must equal the robot's).
    pub n: usize,
    /// Motor torques tau_theta (N m, saturated at each motor's limit).
    pub tau_theta: *mut f64,
    /// Adjuster set-points sigma_d (element units).
    pub sigma_d: *mut f64,
    /// Motor position references theta_d (rad), or NULL.
    pub theta_d: *mut f64,
    /// Desired spring torques tau_d (N m), or NULL.
    pub tau_d: *mut f64,
}

/// The rigid-body terms of one control step given from outside (e.g. by a physics engine
/// from its own model of the links: MuJoCo's `mj_fullM` and `mj_rne`), for
/// [`vst_robot_controller_step_dynamics`]: pointers to row-major n x n matrices and
/// n-vectors, in the convention `M(q) ddq + C(q, dq) dq + g(q) = tau`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct VstRobotDynamics {
    /// Must be `sizeof(VstRobotDynamics)`.
    pub struct_size: usize,
    /// Number of joints (must equal the robot's).
    pub n: usize,
    /// M(q) at the measured q (n x n, kg m^2).
    pub mass: *const f64,
    /// g(q_d), the generalised gravity at the reference (n, N m).
    pub gravity: *const f64,
    /// dg/dq at q_d (n x n, element [i * n + j] = dg_i/dq_j, N m/rad).
    pub gravity_jacobian: *const f64,
    /// tau_d = M(q_d) ddq_d + C(q_d, dq_d) dq_d + g(q_d) (n, N m).
    pub tau_d: *const f64,
    /// The first time derivative of tau_d along the reference (n, N m/s).
    pub dtau_d: *const f64,
    /// The second time derivative of tau_d along the reference (n, N m/s^2).
    pub ddtau_d: *const f64,
}

/// A robot controller (opaque). One thread at a time per handle.
#[repr(C)]
pub struct VstRobotController {
    magic: u64,
    n: usize,
    inner: Box<dyn RobotController + Send>,
    command: RobotCommand,
    reference: Vec<ReferenceSample>,
}
handle!(
    VstRobotController,
    0x5653_5452_4354_524c,
    "robot controller"
);

/// The robot as a plant (opaque): its state, advanced one period of held inputs at a time.
#[repr(C)]
pub struct VstRobotPlant {
    magic: u64,
    robot: Robot,
    stepper: RobotStepper,
}
handle!(VstRobotPlant, 0x5653_5452_504c_4e54, "robot plant");

unsafe fn slice<'a>(p: *const f64, n: usize, what: &str) -> Result<&'a [f64], Fail> {
    if p.is_null() {
        return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "{what} is NULL"));
    }
    // SAFETY: non-null; the caller passes n readable values.
    let s = unsafe { core::slice::from_raw_parts(p, n) };
    for &v in s {
        finite(what, v)?;
    }
    Ok(s)
}

unsafe fn slice_mut<'a>(p: *mut f64, n: usize, what: &str) -> Result<&'a mut [f64], Fail> {
    if p.is_null() {
        return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "{what} is NULL"));
    }
    // SAFETY: non-null; the caller passes n writable values.
    Ok(unsafe { core::slice::from_raw_parts_mut(p, n) })
}

fn check_n(what: &str, n: usize, want: usize) -> Result<(), Fail> {
    if n != want {
        return Err(fail!(
            VstStatus::VST_ERR_WRONG_SIZE,
            "{what} = {n}, but the robot has {want} joints"
        ));
    }
    Ok(())
}

fn check_state_len(n_state: usize, n: usize) -> Result<(), Fail> {
    if n_state != 6 * n {
        return Err(fail!(
            VstStatus::VST_ERR_WRONG_SIZE,
            "n_state = {n_state}, but the robot's state has 6 x {n} values"
        ));
    }
    Ok(())
}

unsafe fn urdf_model(urdf_path: *const c_char) -> Result<RigidBodyModel, Fail> {
    if urdf_path.is_null() {
        return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "urdf_path is NULL"));
    }
    // SAFETY: non-null, NUL-terminated by the caller's contract.
    let path = unsafe { CStr::from_ptr(urdf_path) }.to_str().map_err(|_| {
        fail!(
            VstStatus::VST_ERR_INVALID_ARGUMENT,
            "urdf_path is not UTF-8"
        )
    })?;
    RigidBodyModel::from_urdf_file(path)
        .map_err(|e| fail!(VstStatus::VST_ERR_INVALID_ARGUMENT, "{e}"))
}

/// The number of actuated joints of the URDF file `urdf_path` into `*n`: the number of
/// joints [`vst_robot_create`] needs. Reads and parses the file (allocates).
#[no_mangle]
pub unsafe extern "C" fn vst_urdf_dof(urdf_path: *const c_char, n: *mut usize) -> VstStatus {
    guard(|| unsafe {
        let out = deref_mut(n, "n")?;
        *out = urdf_model(urdf_path)?.nv();
        Ok(())
    })
}

/// Creates a robot from the URDF file `urdf_path` (UTF-8, NUL-terminated) and `n_joints`
/// joints (one per actuated URDF joint, in the URDF's tree order; each is copied), with
/// the plant model `model` (a `VstModelKind` value). Allocates.
#[no_mangle]
pub unsafe extern "C" fn vst_robot_create(
    urdf_path: *const c_char,
    joints: *const *const VstJoint,
    n_joints: usize,
    model: u32,
    out: *mut *mut VstRobot,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        if joints.is_null() {
            return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "joints is NULL"));
        }
        let rigid = urdf_model(urdf_path)?;
        check_n("n_joints", n_joints, rigid.nv())?;
        let mut list = Vec::with_capacity(n_joints);
        for i in 0..n_joints {
            list.push(handle::get(*joints.add(i))?.joint.clone());
        }
        let kind = match model {
            m if m == VstModelKind::VST_MODEL_REDUCED as u32 => ModelKind::Reduced,
            m if m == VstModelKind::VST_MODEL_FULL as u32 => ModelKind::Full,
            v => {
                return Err(fail!(
                    VstStatus::VST_ERR_INVALID_ARGUMENT,
                    "model = {v} is not a VstModelKind (0, 1)"
                ))
            }
        };
        let robot = Robot::new(rigid, list, PlantParams::new(kind))?;
        publish(
            out,
            VstRobot {
                magic: <VstRobot as handle::Handle>::MAGIC,
                robot,
            },
        )
    })
}

/// The robot's number of joints n, into `*n`.
#[no_mangle]
pub unsafe extern "C" fn vst_robot_dof(robot: *const VstRobot, n: *mut usize) -> VstStatus {
    guard(|| unsafe {
        let r = handle::get(robot)?;
        *deref_mut(n, "n")? = r.robot.n();
        Ok(())
    })
}

/// Destroys the robot `*robot` and sets `*robot` to NULL (NULL: no-op). Controllers and
/// plants made from it keep their own copy.
#[no_mangle]
pub unsafe extern "C" fn vst_robot_destroy(robot: *mut *mut VstRobot) -> VstStatus {
    guard(|| unsafe { handle::destroy(robot) })
}

/// Creates any robot controller of the core from the NUL-terminated TOML text `spec`: the
/// core's robot controller spec (`RobotControllerSpec`; the Python API's and the CLI's, the
/// `[controller]` table of a robot file), e.g. `kind = "pd"\nkp = [800.0, 800.0]` or
/// `kind = "state-feedback"\ndesign = "robust"`. Every key is optional and takes the core's
/// default, so `""` is the core's robot default (the modal controller (12) of the paper's
/// design, sampling-aware). `sigma`: the adjuster presets (n values inside each element's
/// range); `q_design` (n values, rad; NULL: zeros): the configuration at which a held-gain
/// kind designs its gains, unused otherwise; `control_dt` (s, > 0): the period the caller
/// steps at, used by the sampling-aware design (docs/control.md Sec. 8). A new robot
/// controller kind of the core needs no C change. A syntax error, an unknown key or kind,
/// or a wrong type is `VST_ERR_INVALID_ARGUMENT` naming it. Allocates (it copies the robot).
#[no_mangle]
pub unsafe extern "C" fn vst_robot_controller_create_from_spec(
    robot: *const VstRobot,
    spec: *const c_char,
    sigma: *const f64,
    q_design: *const f64,
    n: usize,
    control_dt: f64,
    out: *mut *mut VstRobotController,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        let text = spec_text::text(spec, "spec")?;
        let spec: RobotControllerSpec = spec_text::typed(
            spec_text::table(text, "robot controller spec")?,
            "robot controller spec",
        )?;
        if !(control_dt.is_finite() && control_dt > 0.0) {
            return Err(fail!(
                VstStatus::VST_ERR_OUT_OF_RANGE,
                "control_dt = {control_dt} s must be finite and > 0"
            ));
        }
        let r = &handle::get(robot)?.robot;
        check_n("n", n, r.n())?;
        let sigma = slice(sigma, n, "sigma")?;
        let zeros = vec![0.0; n];
        let q_design = if q_design.is_null() {
            &zeros[..]
        } else {
            slice(q_design, n, "q_design")?
        };
        let inner = spec.build(r, sigma, q_design, control_dt)?;
        publish(
            out,
            VstRobotController {
                magic: <VstRobotController as handle::Handle>::MAGIC,
                n,
                inner,
                command: RobotCommand::zeros(n),
                reference: vec![ReferenceSample::default(); n],
            },
        )
    })
}

/// One control step: the command for the period starting at `measurement->t` from the
/// link references `reference` (`n_reference` = n samples), written to `*command`'s arrays
/// only on success. Does not allocate, lock or make system calls. On error the arrays are
/// unchanged: hold the previous command or go to a safe state.
#[no_mangle]
pub unsafe extern "C" fn vst_robot_controller_step(
    controller: *mut VstRobotController,
    measurement: *const VstRobotMeasurement,
    reference: *const VstReferenceSample,
    n_reference: usize,
    command: *mut VstRobotCommand,
) -> VstStatus {
    guard(|| unsafe {
        step_inner(
            controller,
            measurement,
            reference,
            n_reference,
            None,
            command,
        )
    })
}

/// The robot controller steps' one body: `terms` Some for the given rigid-body terms.
unsafe fn step_inner(
    controller: *mut VstRobotController,
    measurement: *const VstRobotMeasurement,
    reference: *const VstReferenceSample,
    n_reference: usize,
    terms: Option<&RigidTerms<'_>>,
    command: *mut VstRobotCommand,
) -> Result<(), Fail> {
    unsafe {
        let c = handle::get_mut(controller)?;
        let m = deref(measurement, "measurement")?;
        let out = deref(command, "command")?;
        check_size::<VstRobotMeasurement>(m.struct_size, "VstRobotMeasurement")?;
        check_size::<VstRobotCommand>(out.struct_size, "VstRobotCommand")?;
        let n = c.n;
        check_n("measurement.n", m.n, n)?;
        check_n("command.n", out.n, n)?;
        check_n("n_reference", n_reference, n)?;
        if reference.is_null() {
            return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "reference is NULL"));
        }
        for i in 0..n {
            let r = &*reference.add(i);
            for v in [r.q, r.dq, r.ddq, r.d3q, r.d4q] {
                finite("reference", v)?;
            }
            c.reference[i] = r.into();
        }
        let meas = RobotMeasurement {
            t: finite("measurement.t", m.t)?,
            theta: slice(m.theta, n, "measurement.theta")?,
            dtheta: slice(m.dtheta, n, "measurement.dtheta")?,
            q: slice(m.q, n, "measurement.q")?,
            dq: slice(m.dq, n, "measurement.dq")?,
            sigma: slice(m.sigma, n, "measurement.sigma")?,
        };
        let tau = slice_mut(out.tau_theta, n, "command.tau_theta")?;
        let sig = slice_mut(out.sigma_d, n, "command.sigma_d")?;
        match terms {
            None => c.inner.step(&meas, &c.reference, &mut c.command)?,
            Some(terms) => c
                .inner
                .step_with_terms(&meas, &c.reference, terms, &mut c.command)?,
        }
        tau.copy_from_slice(&c.command.tau_theta);
        sig.copy_from_slice(&c.command.sigma_d);
        if !out.theta_d.is_null() {
            slice_mut(out.theta_d, n, "command.theta_d")?.copy_from_slice(&c.command.theta_d);
        }
        if !out.tau_d.is_null() {
            slice_mut(out.tau_d, n, "command.tau_d")?.copy_from_slice(&c.command.tau_d);
        }
        Ok(())
    }
}

/// As [`vst_robot_controller_step`], with the rigid-body terms of this step given in
/// `*dynamics` instead of computed from the robot's URDF model (e.g. taken from a physics
/// engine's own model of the links). Every kind takes them: the scheduled and held-gain
/// state feedback use all (gravity compensated at q_d), the PD uses `gravity` only (the
/// others must still be valid, e.g. zeros). Every length and value is checked
/// (`VST_ERR_WRONG_SIZE`, `VST_ERR_NON_FINITE`, `VST_ERR_NULL_POINTER`); on error nothing is
/// written. Does not allocate, lock or make system calls.
#[no_mangle]
pub unsafe extern "C" fn vst_robot_controller_step_dynamics(
    controller: *mut VstRobotController,
    measurement: *const VstRobotMeasurement,
    reference: *const VstReferenceSample,
    n_reference: usize,
    dynamics: *const VstRobotDynamics,
    command: *mut VstRobotCommand,
) -> VstStatus {
    guard(|| unsafe {
        let n = handle::get(controller)?.n;
        let dy = deref(dynamics, "dynamics")?;
        check_size::<VstRobotDynamics>(dy.struct_size, "VstRobotDynamics")?;
        check_n("dynamics.n", dy.n, n)?;
        let terms = RigidTerms {
            mass: slice(dy.mass, n * n, "dynamics.mass")?,
            gravity: slice(dy.gravity, n, "dynamics.gravity")?,
            gravity_jacobian: slice(dy.gravity_jacobian, n * n, "dynamics.gravity_jacobian")?,
            tau_d: slice(dy.tau_d, n, "dynamics.tau_d")?,
            dtau_d: slice(dy.dtau_d, n, "dynamics.dtau_d")?,
            ddtau_d: slice(dy.ddtau_d, n, "dynamics.ddtau_d")?,
        };
        step_inner(
            controller,
            measurement,
            reference,
            n_reference,
            Some(&terms),
            command,
        )
    })
}

/// Clears the controller's internal state (warm starts) before a new run.
#[no_mangle]
pub unsafe extern "C" fn vst_robot_controller_reset(
    controller: *mut VstRobotController,
) -> VstStatus {
    guard(|| unsafe {
        handle::get_mut(controller)?.inner.reset();
        Ok(())
    })
}

/// Destroys the controller `*controller` and sets `*controller` to NULL (NULL: no-op).
#[no_mangle]
pub unsafe extern "C" fn vst_robot_controller_destroy(
    controller: *mut *mut VstRobotController,
) -> VstStatus {
    guard(|| unsafe { handle::destroy(controller) })
}

/// How a robot plant integrates (`vst_robot_plant_create_with_config`): the physics step,
/// the integrator with its tolerances and the divergence bounds, the fields of the core's
/// `SimConfig` a plant uses. `vst_robot_plant_config_default` fills in the core's defaults.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct VstRobotPlantConfig {
    /// Must be `sizeof(VstRobotPlantConfig)`.
    pub struct_size: usize,
    /// Physics step (s, > 0; default: the core's, 1e-4): RK4's and semi-implicit Euler's
    /// step; for the adaptive pair only the unit of `duration` in `vst_robot_plant_advance`.
    pub physics_dt: f64,
    /// A `VstIntegrator` value (default: the core's, RK4).
    pub integrator: u32,
    /// Relative tolerance of the adaptive integrator (-, in [1e-13, 0.1]; default 1e-6).
    /// Checked whatever the integrator.
    pub rtol: f64,
    /// Absolute tolerance of the adaptive integrator (rad, rad/s, J; in [1e-15, 1];
    /// default 1e-8). Checked whatever the integrator.
    pub atol: f64,
    /// Largest |theta|, |q| before a step counts as diverged (rad, > 0; default 1e3).
    pub max_angle: f64,
    /// Largest |dtheta|, |dq| before a step counts as diverged (rad/s, > 0; default 1e4).
    pub max_rate: f64,
}

/// The core's defaults (`SimConfig::default()`, `Tolerance::default()`).
fn default_plant_config() -> VstRobotPlantConfig {
    let d = SimConfig::default();
    let (integrator, tol) = crate::plant::integrator_value(d.integrator);
    VstRobotPlantConfig {
        struct_size: core::mem::size_of::<VstRobotPlantConfig>(),
        physics_dt: d.physics_dt,
        integrator,
        rtol: tol.rtol,
        atol: tol.atol,
        max_angle: d.bounds.max_angle,
        max_rate: d.bounds.max_rate,
    }
}

/// Fills `*config` with the core's defaults: its physics step (1e-4 s) and integrator
/// (RK4), the adaptive integrator's tolerances (rtol 1e-6, atol 1e-8), divergence bounds
/// 1e3 rad and 1e4 rad/s.
#[no_mangle]
pub unsafe extern "C" fn vst_robot_plant_config_default(
    config: *mut VstRobotPlantConfig,
) -> VstStatus {
    guard(|| unsafe {
        *deref_mut(config, "config")? = default_plant_config();
        Ok(())
    })
}

/// Creates the robot as a plant at `initial` = [theta, q, sigma, dtheta, dq, dsigma]
/// (`n_state` = 6 n values), time 0, integrated as `config` says (its `struct_size` must
/// be `sizeof(VstRobotPlantConfig)`, else `VST_ERR_WRONG_SIZE`). A bad `integrator` is
/// `VST_ERR_INVALID_ARGUMENT`; `rtol`, `atol` NaN or infinite `VST_ERR_NON_FINITE`,
/// outside their ranges (or `physics_dt`, `max_angle`, `max_rate` <= 0)
/// `VST_ERR_OUT_OF_RANGE`. Allocates (it copies the robot).
#[no_mangle]
pub unsafe extern "C" fn vst_robot_plant_create_with_config(
    robot: *const VstRobot,
    initial: *const f64,
    n_state: usize,
    config: *const VstRobotPlantConfig,
    out: *mut *mut VstRobotPlant,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        let c = *deref(config, "config")?;
        check_size::<VstRobotPlantConfig>(c.struct_size, "VstRobotPlantConfig")?;
        create_plant(robot, initial, n_state, &c, out)
    })
}

/// Creates the robot as a plant at `initial` = [theta, q, sigma, dtheta, dq, dsigma]
/// (`n_state` = 6 n values), time 0, integrated with steps of `physics_dt` (s, > 0) by
/// `integrator` (a `VstIntegrator` value: RK4, semi-implicit Euler, or the adaptive
/// Dormand-Prince 5(4) at the core's default tolerances, `physics_dt` then only sets the
/// unit of `duration` in `vst_robot_plant_advance`), the other settings at the core's
/// defaults: `vst_robot_plant_create_with_config` with those two fields set. Allocates
/// (it copies the robot).
#[no_mangle]
pub unsafe extern "C" fn vst_robot_plant_create(
    robot: *const VstRobot,
    initial: *const f64,
    n_state: usize,
    physics_dt: f64,
    integrator: u32,
    out: *mut *mut VstRobotPlant,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        let c = VstRobotPlantConfig {
            physics_dt,
            integrator,
            ..default_plant_config()
        };
        create_plant(robot, initial, n_state, &c, out)
    })
}

/// The plant of `config` (checked) at `initial`, published into `*out`.
unsafe fn create_plant(
    robot: *const VstRobot,
    initial: *const f64,
    n_state: usize,
    c: &VstRobotPlantConfig,
    out: *mut *mut VstRobotPlant,
) -> Result<(), Fail> {
    unsafe {
        let r = &handle::get(robot)?.robot;
        check_state_len(n_state, r.n())?;
        let initial = slice(initial, n_state, "initial")?;
        let mut config = SimConfig {
            physics_dt: finite("physics_dt", c.physics_dt)?,
            integrator: crate::plant::integrator_of(
                c.integrator,
                Tolerance {
                    rtol: c.rtol,
                    atol: c.atol,
                },
            )?,
            ..SimConfig::default()
        };
        for (name, v) in [("max_angle", c.max_angle), ("max_rate", c.max_rate)] {
            if v.is_nan() || v <= 0.0 {
                return Err(fail!(
                    VstStatus::VST_ERR_OUT_OF_RANGE,
                    "{name} = {v} must be > 0"
                ));
            }
        }
        config.bounds.max_angle = c.max_angle;
        config.bounds.max_rate = c.max_rate;
        let stepper = RobotStepper::new(r, initial, &config)?;
        publish(
            out,
            VstRobotPlant {
                magic: <VstRobotPlant as handle::Handle>::MAGIC,
                robot: r.clone(),
                stepper,
            },
        )
    }
}

/// Integrates `duration` s (a whole number of physics steps) with the motor torques
/// `tau_theta` (N m) and adjuster set-points `sigma_d` held (n values each). Does not
/// allocate. On `VST_ERR_DIVERGED` the state stays at the last good step.
#[no_mangle]
pub unsafe extern "C" fn vst_robot_plant_advance(
    plant: *mut VstRobotPlant,
    tau_theta: *const f64,
    sigma_d: *const f64,
    n: usize,
    duration: f64,
) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get_mut(plant)?;
        check_n("n", n, p.robot.n())?;
        let tau = slice(tau_theta, n, "tau_theta")?;
        let sig = slice(sigma_d, n, "sigma_d")?;
        p.stepper
            .advance(&p.robot, tau, sig, duration)
            .map_err(|e| Fail::with_message(e, p.stepper.failure(&e)))?;
        Ok(())
    })
}

/// The plant's state [theta, q, sigma, dtheta, dq, dsigma] (`n_state` = 6 n values) into
/// `state`, its time (s) into `*t` (NULL: not wanted).
#[no_mangle]
pub unsafe extern "C" fn vst_robot_plant_state(
    plant: *const VstRobotPlant,
    state: *mut f64,
    n_state: usize,
    t: *mut f64,
) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get(plant)?;
        check_state_len(n_state, p.robot.n())?;
        let out = slice_mut(state, n_state, "state")?;
        out.copy_from_slice(&p.stepper.state()[..n_state]);
        if !t.is_null() {
            *t = p.stepper.time();
        }
        Ok(())
    })
}

/// Destroys the plant `*plant` and sets `*plant` to NULL (NULL: no-op).
#[no_mangle]
pub unsafe extern "C" fn vst_robot_plant_destroy(plant: *mut *mut VstRobotPlant) -> VstStatus {
    guard(|| unsafe { handle::destroy(plant) })
}
