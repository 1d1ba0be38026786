//! Presets: the inverse maps of the elastic elements (paper Sec. IV-A, Figs. 8, 9, 11,
//! Appendix). Given a desired torque tau_d (17) and stiffness k_d, find the adjuster
//! position sigma_d and the deflection phi_d used in (18).
//!
//! [`deflection_for_torque`], [`solve_preset`] and [`stiffness_range_at_torque`] allocate
//! nothing; the plot-data functions return `Vec`s.

mod deflection;
mod plot;
mod range;
mod roots;
mod solve;

pub use deflection::{deflection_for_torque, torque_range_at_sigma, DeflectionBracket};
pub use plot::{
    preset_curves, preset_curves_at, stiffness_envelope, CurvePoint, EnvelopePoint, PresetCurve,
};
pub use range::{stiffness_range_at_torque, torque_limits};
pub(crate) use solve::solve_preset_in_range;
pub use solve::{solve_preset, Preset, LINEAR_STIFFNESS_TOL};
