//! Reference trajectories of the core (`sim::Reference`), sampled without a handle.

use crate::error::{fail, guard, VstStatus};
use crate::handle::{deref, deref_mut, finite};
use crate::types::VstReferenceSample;
use varistiff_core::sim::Reference;

/// Values of [`VstReference::kind`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VstReferenceKind {
    /// q_d = q0.
    VST_REFERENCE_HOLD = 0,
    /// The C4 smooth step from q0 to q1 starting at t0 taking `duration` (the CLI's
    /// `--reference step`: q0 = 0, q1 = amplitude, t0 = 0.5 s, duration 0.5 s).
    VST_REFERENCE_SMOOTH_STEP = 1,
    /// Ramp from q0 at t0 with `rate` for `duration`, then hold.
    VST_REFERENCE_RAMP = 2,
    /// Rectangular velocity profile (Fig. 16): `rate` is the velocity, `edge` the edge time.
    VST_REFERENCE_VELOCITY_PROFILE = 3,
}

/// A reference trajectory. Unused fields are ignored.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VstReference {
    /// A `VstReferenceKind` value.
    pub kind: u32,
    /// Start position (rad).
    pub q0: f64,
    /// End position of the smooth step (rad).
    pub q1: f64,
    /// Start time (s).
    pub t0: f64,
    /// Duration (s, > 0).
    pub duration: f64,
    /// Ramp rate or profile velocity (rad/s).
    pub rate: f64,
    /// Edge time of the velocity profile (s, > 0).
    pub edge: f64,
}

fn to_core(r: &VstReference) -> Result<Reference, crate::error::Fail> {
    let c = match r.kind {
        0 => Reference::Hold { q: r.q0 },
        1 => Reference::SmoothStep {
            q0: r.q0,
            q1: r.q1,
            t0: r.t0,
            duration: r.duration,
        },
        2 => Reference::Ramp {
            q0: r.q0,
            rate: r.rate,
            t0: r.t0,
            duration: r.duration,
        },
        3 => Reference::VelocityProfile {
            q0: r.q0,
            velocity: r.rate,
            t0: r.t0,
            duration: r.duration,
            edge: r.edge,
        },
        k => {
            return Err(fail!(
                VstStatus::VST_ERR_INVALID_ARGUMENT,
                "kind = {k} is not a VstReferenceKind (0..=3)"
            ))
        }
    };
    c.validate()?;
    Ok(c)
}

/// The sample of `reference` at time `t` (s): q_d and its first four derivatives.
/// Validates the reference each call (cheap, no allocation).
#[no_mangle]
pub unsafe extern "C" fn vst_reference_sample(
    reference: *const VstReference,
    t: f64,
    sample: *mut VstReferenceSample,
) -> VstStatus {
    guard(|| unsafe {
        let r = to_core(deref(reference, "reference")?)?;
        finite("t", t)?;
        *deref_mut(sample, "sample")? = r.sample(t).into();
        Ok(())
    })
}
