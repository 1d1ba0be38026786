//! How well damped a joint's loop is as it is *sampled*: the check behind the front ends'
//! `min_sampled_damping` and their warning on a poorly damped or unstable choice (a design,
//! a control rate or a joint that the continuous analysis calls fine).

use super::{damping_ratio, LinearPlant, SampledPlant};
use crate::controller::Gains;
use crate::error::Result;

/// Damping ratio below which a front end warns that the sampled loop is poorly damped.
pub const MIN_SAMPLED_DAMPING: f64 = 0.3;

/// The smallest damping ratio of the linearised joint (8)-(9) under the gains `g` of (12),
/// with the motor torque held over the control period `control_dt` (s, > 0): each
/// eigenvalue z of the one-period map read as the pole s = ln(z) / T, damping -Re s / |s|
/// (negative: unstable; a deadbeat z = 0 counts as 1). Errors: those of
/// [`SampledPlant::new`] (a non-positive period, or one spanning many plant periods), and
/// `NonFinite` when the gains give no finite eigenvalues.
pub fn sampled_damping(plant: &LinearPlant, g: &Gains, control_dt: f64) -> Result<f64> {
    let poles = SampledPlant::new(plant, control_dt)?.poles(g).ok_or(
        crate::error::VsaError::NonFinite {
            name: "gains",
            value: f64::NAN,
        },
    )?;
    Ok(poles
        .iter()
        .map(|s| damping_ratio(*s))
        .fold(f64::INFINITY, f64::min))
}

#[cfg(test)]
mod tests;
