//! Reference trajectories of the core (`sim::Reference`), sampled without a handle.

use crate::error::{fail, guard, VstStatus};
use crate::handle::{deref, deref_mut, finite};
use crate::types::VstReferenceSample;
use varistiff_core::sim::Reference;
use varistiff_core::spec::ReferenceSpec;

/// Values of [`VstReference::kind`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VstReferenceKind {
    /// q_d = q0.
    VST_REFERENCE_HOLD = 0,
    /// The C4 smooth step from q0 to q1 starting at t0 taking `duration` (the CLI's
    /// `--reference step` is `vst_reference_default`'s with q1 = amplitude).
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

/// The core's default reference of `kind` (a `VstReferenceKind` value): the step and ramp
/// of `varistiff simulate --reference step|ramp` (its `--amplitude` is q1, the ramp's
/// rate), the paper's Fig. 16 profile, a hold at 0. The front ends' move timing lives
/// there once (`StepSpec::default()`); build references from it rather than from literals.
#[no_mangle]
pub unsafe extern "C" fn vst_reference_default(
    kind: u32,
    reference: *mut VstReference,
) -> VstStatus {
    guard(|| unsafe {
        let out = deref_mut(reference, "reference")?;
        let spec = ReferenceSpec::defaults()
            .into_iter()
            .find(|d| kind_of(d) == kind)
            .ok_or_else(|| {
                fail!(
                    VstStatus::VST_ERR_INVALID_ARGUMENT,
                    "kind = {kind} is not a VstReferenceKind (0..=3)"
                )
            })?;
        *out = from_core(&spec.to_reference()?, kind);
        Ok(())
    })
}

/// The `VstReferenceKind` value of a spec.
fn kind_of(spec: &ReferenceSpec) -> u32 {
    let k = match spec {
        ReferenceSpec::Hold(_) => VstReferenceKind::VST_REFERENCE_HOLD,
        ReferenceSpec::Step(_) => VstReferenceKind::VST_REFERENCE_SMOOTH_STEP,
        ReferenceSpec::Ramp(_) => VstReferenceKind::VST_REFERENCE_RAMP,
        ReferenceSpec::RectVelocity(_) => VstReferenceKind::VST_REFERENCE_VELOCITY_PROFILE,
    };
    k as u32
}

/// The C layout of a core reference (`to_core`'s inverse).
fn from_core(r: &Reference, kind: u32) -> VstReference {
    let mut out = VstReference {
        kind,
        ..VstReference::default()
    };
    match *r {
        Reference::Hold { q } => out.q0 = q,
        Reference::SmoothStep {
            q0,
            q1,
            t0,
            duration,
        } => {
            (out.q0, out.q1, out.t0, out.duration) = (q0, q1, t0, duration);
        }
        Reference::Ramp {
            q0,
            rate,
            t0,
            duration,
        } => {
            (out.q0, out.rate, out.t0, out.duration) = (q0, rate, t0, duration);
        }
        Reference::VelocityProfile {
            q0,
            velocity,
            t0,
            duration,
            edge,
        } => {
            (out.q0, out.rate, out.t0, out.duration, out.edge) = (q0, velocity, t0, duration, edge);
        }
    }
    out
}
