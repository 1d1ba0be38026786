//! Built-in parameter sets. The DLR tables are not available: the VS-Joint and QA-Joint sets
//! are representative (tuned so that the paper's qualitative facts hold, see the tests);
//! qbmove and BAVS use the VIACTORS toolbox defaults. Every number's provenance is in
//! docs/parameters.md. The elements' values are the defaults of their kinds' specs
//! (`crate::spec::ElementSpec`, `spec/element.rs`), the one place they live.

use crate::error::Result;
use crate::joint::{Inertias, Joint};
use crate::spec::{
    BavsSpec, CamRollerSpec, ElementSpec, LinearSpec, QuasiAntagonisticSpec, SinhAntagonisticSpec,
};

/// Names of the built-in joints.
pub const JOINT_NAMES: [&str; 5] = ["vs_joint", "qa_joint", "sea", "qbmove", "bavs"];

/// Link-side motor speed limit of the DLR joints and the SEA (rad/s, assumed; the value of
/// the bang-bang check in /work/shared/reference/next-anchors.md).
const DLR_DTHETA_MAX: f64 = 3.0;
/// Time the DLR adjusters take over their whole sigma range at full speed (s, assumed):
/// dsigma_max = range / this.
const DLR_ADJUST_TIME: f64 = 0.2;
/// Speed limit of the two-motor joints' motors (rad/s, assumed), used for both the
/// positioning and the co-contraction coordinate (their coupling |dtheta| + |dsigma| <=
/// the motor limit is not modelled).
const TWO_MOTOR_SPEED_MAX: f64 = 6.0;

/// Inertias of the DLR joints (assumed): J_theta = J_q = 0.5 kg m^2, the small ones two
/// orders lower (paper footnote 3), harmonic drive ratio 100.
fn dlr_inertias() -> Inertias {
    Inertias {
        j_theta: 0.5,
        j_q: 0.5,
        j_c: 0.005,
        j_r: 0.005,
        j_sigma: 0.005,
        gear_ratio: 100.0,
    }
}

/// Representative DLR VS-Joint: circular-groove cam (rho = 10 mm, contact radius 30 mm),
/// spring 100 kN/m, preload 2..30 mm, deflection limit 0.2 rad. k_phi(0) = 270 N m/rad at
/// 100 % preset, 43 N m/rad at 10 %; max torque about 72 N m.
pub fn vs_joint() -> Result<Joint> {
    let element = ElementSpec::CamRoller(CamRollerSpec::default()).build()?;
    Joint::new(element, dlr_inertias(), 100.0)?
        .with_speed_limits(DLR_DTHETA_MAX, 0.028 / DLR_ADJUST_TIME)
}

/// Representative DLR QA-Joint, law (19)-(20): a = 15 N m, b = 8 1/rad, sigma in
/// [0, 0.3] rad (0 stiffest), deflection limit 0.2 rad. k_phi(0) = 240 N m/rad at 100 %
/// preset, 28 N m/rad at 10 %; max torque about 71 N m.
pub fn qa_joint() -> Result<Joint> {
    let element = ElementSpec::QuasiAntagonistic(QuasiAntagonisticSpec::default()).build()?;
    Joint::new(element, dlr_inertias(), 100.0)?
        .with_speed_limits(DLR_DTHETA_MAX, 0.3 / DLR_ADJUST_TIME)
}

/// A series elastic actuator with a linear spring of 300 N m/rad, deflection limit 0.3 rad,
/// on the same (assumed) inertias as the DLR joints but without the small bodies.
pub fn sea() -> Result<Joint> {
    Joint::new(
        ElementSpec::Linear(LinearSpec::default()).build()?,
        Inertias {
            j_theta: 0.5,
            j_q: 0.5,
            j_c: 0.0,
            j_r: 0.0,
            j_sigma: 0.0,
            gear_ratio: 100.0,
        },
        100.0,
    )?
    .with_speed_limits(DLR_DTHETA_MAX, f64::INFINITY)
}

/// Two-motor inertias: with motor inertia J_m each, theta = (theta_1 + theta_2)/2 and
/// sigma = (theta_1 - theta_2)/2 give J_theta = J_sigma = 2 J_m. Link inertia assumed.
fn two_motor_inertias(j_m: f64, j_q: f64) -> Inertias {
    Inertias {
        j_theta: 2.0 * j_m,
        j_q,
        j_c: 0.0,
        j_r: 0.0,
        j_sigma: 2.0 * j_m,
        gear_ratio: 1.0,
    }
}

/// qbmove (VIACTORS toolbox defaults): k = 0.0019 N m, a = 8.9992 1/rad, spring deflection
/// limit 0.8 rad, co-contraction up to 0.6 rad (assumed), motor inertia 0.0233 kg m^2, max
/// torque 6 N m per motor (tau_theta = tau_1 + tau_2 up to 12 N m).
pub fn qbmove() -> Result<Joint> {
    let element = ElementSpec::SinhAntagonistic(SinhAntagonisticSpec::default()).build()?;
    Joint::new(element, two_motor_inertias(0.0233, 0.01), 12.0)?
        .with_speed_limits(TWO_MOTOR_SPEED_MAX, TWO_MOTOR_SPEED_MAX)
}

/// DLR BAVS (VIACTORS toolbox defaults): kk a = 0.194 N m, kk b = 0.381 N m, ke = 8.71 1/rad,
/// spring deflection limit 0.27 rad, co-contraction up to 0.17 rad (assumed), motor inertia
/// 0.0233 kg m^2.
pub fn bavs() -> Result<Joint> {
    let element = ElementSpec::Bavs(BavsSpec::default()).build()?;
    Joint::new(element, two_motor_inertias(0.0233, 0.05), 12.0)?
        .with_speed_limits(TWO_MOTOR_SPEED_MAX, TWO_MOTOR_SPEED_MAX)
}

/// A built-in joint by name, or `None`.
pub fn by_name(name: &str) -> Option<Result<Joint>> {
    match name {
        "vs_joint" => Some(vs_joint()),
        "qa_joint" => Some(qa_joint()),
        "sea" => Some(sea()),
        "qbmove" => Some(qbmove()),
        "bavs" => Some(bavs()),
        _ => None,
    }
}
