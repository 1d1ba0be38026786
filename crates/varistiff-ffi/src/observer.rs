//! The momentum observer (collision detection) on a robot: create from a robot handle with
//! K_O and the thresholds per joint, step once per control period with the measurement,
//! read the residual and the first detection. An optional band-pass on the residual
//! (`vst_observer_set_band`) separates a collision from slow model error and from noise.
//! Create and set_band allocate; step does not.

use crate::error::{fail, guard, Fail, VstStatus};
use crate::handle::{self, check_size, deref, deref_mut, finite, handle, null_out, publish};
use crate::robot::{VstRobot, VstRobotMeasurement};
use varistiff_core::observer::{
    auto_threshold, BandPass, Detector, MomentumObserver, ResidualStats,
};
use varistiff_core::robot::RobotMeasurement;

/// The default distance of the `retract` reaction (rad): every link reference moves by at
/// most this much, along the residual at detection (the core's
/// `Reaction::DEFAULT_RETRACT`, checked by a test).
pub const VST_RETRACT_DISTANCE: f64 = 0.1;

/// A momentum observer with its detector (opaque). One thread at a time per handle.
#[repr(C)]
pub struct VstObserver {
    magic: u64,
    n: usize,
    observer: MomentumObserver,
    detector: Detector,
    /// RMS and peak of the filtered residual since create, reset or set_band (for
    /// `vst_observer_auto_threshold`).
    stats: ResidualStats,
}
handle!(VstObserver, 0x5653_544f_4253_5256, "observer");

/// The first detection since create or reset.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct VstDetection {
    /// Must be `sizeof(VstDetection)`.
    pub struct_size: usize,
    /// 1 once a collision was detected, else 0 (then the fields below are 0).
    pub detected: i32,
    /// Time of detection (s).
    pub t: f64,
    /// The joint (0-based) whose |r_i| / threshold_i was largest.
    pub joint: usize,
    /// Sign of that joint's residual (+1 or -1).
    pub sign: f64,
    /// That joint's residual then (N m).
    pub residual: f64,
}

unsafe fn read<'a>(p: *const f64, n: usize, what: &str) -> Result<&'a [f64], Fail> {
    if p.is_null() {
        return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "{what} is NULL"));
    }
    // SAFETY: non-null; the caller passes n readable values.
    Ok(unsafe { core::slice::from_raw_parts(p, n) })
}

fn check_n(what: &str, n: usize, want: usize) -> Result<(), Fail> {
    if n != want {
        return Err(fail!(
            VstStatus::VST_ERR_WRONG_SIZE,
            "{what} = {n}, but the observer has {want} joints"
        ));
    }
    Ok(())
}

/// Creates an observer for `robot` with K_O `gain` (1/s, > 0) and `threshold` (N m, > 0,
/// INFINITY: never) per joint, `n` values each. Allocates (it copies the robot).
#[no_mangle]
pub unsafe extern "C" fn vst_observer_create(
    robot: *const VstRobot,
    gain: *const f64,
    threshold: *const f64,
    n: usize,
    out: *mut *mut VstObserver,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        let r = handle::get(robot)?.robot();
        check_n("n", n, r.n())?;
        let observer = MomentumObserver::new(r, read(gain, n, "gain")?)?;
        let detector = Detector::new(read(threshold, n, "threshold")?, None)?;
        publish(
            out,
            VstObserver {
                magic: <VstObserver as handle::Handle>::MAGIC,
                n,
                observer,
                detector,
                stats: ResidualStats::new(n),
            },
        )
    })
}

/// One observer update from `measurement` (times must increase): writes the residual r
/// (N m, `n_residual` = n values) and sets `*detected` to 1 on the step that first crosses
/// a threshold, else 0 (`detected` may be NULL). tau_J is the spring torque from the
/// measured deflection and adjuster through the element. Does not allocate.
#[no_mangle]
pub unsafe extern "C" fn vst_observer_step(
    observer: *mut VstObserver,
    measurement: *const VstRobotMeasurement,
    residual: *mut f64,
    n_residual: usize,
    detected: *mut i32,
) -> VstStatus {
    guard(|| unsafe { step(observer, measurement, None, residual, n_residual, detected) })
}

/// [`vst_observer_step`] with tau_J measured: `tau_measured` holds the joint torque per
/// joint (N m, finite, `n_tau` = n values), e.g. a joint-torque sensor's, used instead of
/// the element's torque at the measured deflection; the rest of the update is the same.
/// Errors: `VST_ERR_NULL_POINTER` for a NULL `tau_measured`, `VST_ERR_WRONG_SIZE` for
/// `n_tau` != n, `VST_ERR_NON_FINITE` for a non-finite torque. Does not allocate.
#[no_mangle]
pub unsafe extern "C" fn vst_observer_step_torque(
    observer: *mut VstObserver,
    measurement: *const VstRobotMeasurement,
    tau_measured: *const f64,
    n_tau: usize,
    residual: *mut f64,
    n_residual: usize,
    detected: *mut i32,
) -> VstStatus {
    guard(|| unsafe {
        let n = handle::get(observer)?.n;
        check_n("n_tau", n_tau, n)?;
        let tau = read(tau_measured, n, "tau_measured")?;
        step(
            observer,
            measurement,
            Some(tau),
            residual,
            n_residual,
            detected,
        )
    })
}

unsafe fn step(
    observer: *mut VstObserver,
    measurement: *const VstRobotMeasurement,
    tau: Option<&[f64]>,
    residual: *mut f64,
    n_residual: usize,
    detected: *mut i32,
) -> Result<(), Fail> {
    unsafe {
        let o = handle::get_mut(observer)?;
        let m = deref(measurement, "measurement")?;
        check_size::<VstRobotMeasurement>(m.struct_size, "VstRobotMeasurement")?;
        let n = o.n;
        check_n("measurement.n", m.n, n)?;
        check_n("n_residual", n_residual, n)?;
        if residual.is_null() {
            return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "residual is NULL"));
        }
        let meas = RobotMeasurement {
            t: finite("measurement.t", m.t)?,
            theta: read(m.theta, n, "measurement.theta")?,
            dtheta: read(m.dtheta, n, "measurement.dtheta")?,
            q: read(m.q, n, "measurement.q")?,
            dq: read(m.dq, n, "measurement.dq")?,
            sigma: read(m.sigma, n, "measurement.sigma")?,
        };
        let r = match tau {
            None => o.observer.step(&meas)?,
            Some(tau) => o.observer.step_with_torque(&meas, tau)?,
        };
        let fresh = o.detector.update(meas.t, r)?;
        o.stats.add(o.detector.filtered());
        core::slice::from_raw_parts_mut(residual, n).copy_from_slice(r);
        if !detected.is_null() {
            *detected = i32::from(fresh);
        }
        Ok(())
    }
}

/// The first detection since create or reset into `*detection` (its `struct_size` set by
/// the caller).
#[no_mangle]
pub unsafe extern "C" fn vst_observer_detection(
    observer: *const VstObserver,
    detection: *mut VstDetection,
) -> VstStatus {
    guard(|| unsafe {
        let o = handle::get(observer)?;
        let out = deref_mut(detection, "detection")?;
        check_size::<VstDetection>(out.struct_size, "VstDetection")?;
        *out = match o.detector.detection() {
            Some(d) => VstDetection {
                struct_size: out.struct_size,
                detected: 1,
                t: d.t,
                joint: d.joint,
                sign: d.sign,
                residual: d.residual,
            },
            None => VstDetection {
                struct_size: out.struct_size,
                ..VstDetection::default()
            },
        };
        Ok(())
    })
}

/// Sets the band-pass the thresholds act on (docs/safety.md): a first-order high-pass at
/// `low_hz` (Hz, >= 0; 0 = none) and a low-pass at `high_hz` (Hz, > low_hz; INFINITY =
/// none), Tustin at the step's interval. `low_hz = 0` and `high_hz = INFINITY` remove it.
/// Forgets the detection and the filter's memory, as `vst_observer_reset` does for the
/// detector. Allocates: call it before a run, not in the control loop.
#[no_mangle]
pub unsafe extern "C" fn vst_observer_set_band(
    observer: *mut VstObserver,
    low_hz: f64,
    high_hz: f64,
) -> VstStatus {
    guard(|| unsafe {
        let o = handle::get_mut(observer)?;
        let band = BandPass { low_hz, high_hz };
        band.validate()?;
        let none = low_hz == 0.0 && high_hz == f64::INFINITY;
        o.detector = Detector::new(o.detector.threshold(), (!none).then_some(band))?;
        o.stats = ResidualStats::new(o.n);
        Ok(())
    })
}

/// The residual of the last step after the band-pass (N m, `n` values into `filtered`);
/// without a band-pass the residual itself. Does not allocate.
#[no_mangle]
pub unsafe extern "C" fn vst_observer_filtered(
    observer: *const VstObserver,
    filtered: *mut f64,
    n: usize,
) -> VstStatus {
    guard(|| unsafe {
        let o = handle::get(observer)?;
        check_n("n", n, o.n)?;
        if filtered.is_null() {
            return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "filtered is NULL"));
        }
        core::slice::from_raw_parts_mut(filtered, n).copy_from_slice(o.detector.filtered());
        Ok(())
    })
}

/// The robot model's g(q) at the last step's measured q (N m, `n` values into `gravity`;
/// zero before the first step): the motor torque of the `float` reaction (gravity
/// compensation only, docs/safety.md). Does not allocate.
#[no_mangle]
pub unsafe extern "C" fn vst_observer_gravity(
    observer: *const VstObserver,
    gravity: *mut f64,
    n: usize,
) -> VstStatus {
    guard(|| unsafe {
        let o = handle::get(observer)?;
        check_n("n", n, o.n)?;
        if gravity.is_null() {
            return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "gravity is NULL"));
        }
        core::slice::from_raw_parts_mut(gravity, n).copy_from_slice(o.observer.gravity());
        Ok(())
    })
}

/// The automatic threshold (N m, `n` values into `threshold`) by the core's documented
/// rule, max(6 rms, 1.5 peak, 0.05 N m) per joint of the filtered residual (after the
/// band-pass), from every step since create, reset or `vst_observer_set_band`: step the
/// observer through a collision-free calibration run of the motion, then read the
/// thresholds the same motion with contacts should use (docs/safety.md). Does not
/// allocate.
#[no_mangle]
pub unsafe extern "C" fn vst_observer_auto_threshold(
    observer: *const VstObserver,
    threshold: *mut f64,
    n: usize,
) -> VstStatus {
    guard(|| unsafe {
        let o = handle::get(observer)?;
        check_n("n", n, o.n)?;
        if threshold.is_null() {
            return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "threshold is NULL"));
        }
        auto_threshold(&o.stats, core::slice::from_raw_parts_mut(threshold, n));
        Ok(())
    })
}

/// Forgets the run: the next step is the new t = 0 (r = 0), no detection.
#[no_mangle]
pub unsafe extern "C" fn vst_observer_reset(observer: *mut VstObserver) -> VstStatus {
    guard(|| unsafe {
        let o = handle::get_mut(observer)?;
        o.observer.reset();
        o.detector.reset();
        o.stats.clear();
        Ok(())
    })
}

/// Destroys the observer `*observer` and sets `*observer` to NULL (NULL: no-op).
#[no_mangle]
pub unsafe extern "C" fn vst_observer_destroy(observer: *mut *mut VstObserver) -> VstStatus {
    guard(|| unsafe { handle::destroy(observer) })
}
