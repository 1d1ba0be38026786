//! The paper's controller (Section IV): linearisation (8)-(10), gain scheduling for (14),
//! state-feedback controller (12) with feed-forward (11) and desired torque (13), stiffness
//! and position presets (15)-(18), and baseline controllers; the same on n joints in
//! [`robot`]. See `docs/control.md`.

// `!(x > y)` is used on purpose: it is also true for NaN, which must take the safe branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bounds;
pub mod design;
pub mod linear_plant;
mod optimize;
pub mod poles;
pub mod robust;
pub mod sampled_check;
pub mod sampled_design;
pub mod scheduler;

/// The gravity load g(q) = m g l sin q: the plant's type ([`crate::dynamics::Gravity`]),
/// a controller's model built by [`Gravity::new`] from m g l.
pub use crate::dynamics::Gravity;
pub use bounds::GainBounds;
pub use design::{
    closed_loop_polynomial, design_gains, gains_for_polynomial, kp_for_total_stiffness,
    target_polynomial, total_stiffness, PoleTargets, DEFAULT_RATIOS, DEFAULT_XI,
};
pub use linear_plant::{LinearPlant, INPUT_NAMES, OUTPUT_NAMES, STATE_NAMES};
pub use poles::{damping_ratio, pair_roots, quartic_roots, sorted_damping};
pub use robust::{Design, RobustDesign};
pub use sampled_check::{sampled_damping, MIN_SAMPLED_DAMPING};
pub use sampled_design::{sampled_design_gains, SampledPlant};
pub use scheduler::{
    Budget, DesignMode, GainScheduler, ScheduleOutput, StartGrid, StartTable, DEFAULT_EVAL_BUDGET,
};
pub mod baseline;
pub mod nominal;
pub mod robot;
pub mod state_feedback;

pub use baseline::{gains_at, MotorPd};
pub use nominal::Nominal;
pub use state_feedback::{
    ControllerConfig, FeedForward, GainPolicy, GravityCompensation, ScheduleOn,
    StateFeedbackController, StiffnessMode,
};
