//! Rigid-body dynamics of a kinematic tree of revolute joints on a fixed base, in f64:
//! the link side M(q) ddq + C(q, dq) dq + g(q) = tau of the n-joint elastic-joint model
//! (the paper's (6) per joint). Model/data split: [`RigidBodyModel`] is immutable and
//! validated (read from URDF or built in code), [`RigidBodyData`] the preallocated
//! workspace. Every algorithm is allocation-free, takes slices of length nv (matrices
//! row-major nv x nv), fails only on a length mismatch and lets non-finite inputs
//! propagate as NaN.
//!
//! - [`rnea`] gives M ddq + C dq + g, [`nonlinear_effects`] h = C dq + g;
//! - [`crba`] gives M(q), [`crba_diagonal`] its diagonal alone;
//! - [`aba`] gives the forward dynamics, with an optional per-joint armature;
//! - [`gravity_torque`] and [`gravity_jacobian`] give g(q) and dg/dq,
//!   [`gravity_jacobian_diagonal`] the diagonal of dg/dq;
//! - [`world_kinematics_near`] prepares the pose at a q close to the last one cheaply,
//!   [`rnea_near_pair`] gives `rnea` at two such q together;
//! - [`kinetic_energy`] and [`potential_energy`] give the energies;
//! - [`momentum_and_coriolis_transpose`] gives p = M dq and C' dq (the momentum observer).

mod aba;
mod crba;
mod data;
mod energy;
mod error;
mod gravity;
mod kinematics;
mod model;
mod momentum;
mod rnea;
mod rnea_pair;
pub mod spatial;
mod urdf;

pub use aba::aba;
pub use crba::{crba, crba_diagonal};
pub use data::RigidBodyData;
pub use energy::{kinetic_energy, potential_energy};
pub use error::UrdfError;
pub use gravity::{gravity_jacobian, gravity_jacobian_diagonal, gravity_torque};
pub use kinematics::world_kinematics_near;
pub use model::{JointSpec, MassProperties, RigidBodyModel, DEFAULT_GRAVITY};
pub use momentum::momentum_and_coriolis_transpose;
pub use rnea::{nonlinear_effects, rnea};
pub use rnea_pair::rnea_near_pair;
