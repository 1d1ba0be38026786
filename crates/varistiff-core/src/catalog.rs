//! Built-in parameter sets. The DLR tables are not available: these sets are representative
//! and documented in docs/parameters.md (every number's provenance).

use crate::elastic::{
    CamProfile, CamRollerSpring, ElasticElement, LinearSpring, QuasiAntagonistic,
};
use crate::error::Result;
use crate::joint::{Inertias, Joint};

/// Names of the built-in joints.
pub const JOINT_NAMES: [&str; 3] = ["vs_joint", "qa_joint", "sea"];

/// Representative DLR VS-Joint: circular-groove cam, roller, linear spring.
pub fn vs_joint() -> Result<Joint> {
    let profile = CamProfile::circular_groove(0.006, 0.02)?;
    let element = CamRollerSpring::new(60_000.0, profile, 0.001, 0.02, 0.22)?;
    Joint::new(
        ElasticElement::CamRoller(element),
        Inertias {
            j_theta: 0.3,
            j_q: 0.6,
            j_c: 0.003,
            j_r: 0.05,
            j_sigma: 0.002,
            gear_ratio: 100.0,
        },
        60.0,
    )
}

/// Representative DLR QA-Joint: quasi-antagonistic exponential law (19)-(20).
pub fn qa_joint() -> Result<Joint> {
    let element = QuasiAntagonistic::new(2.0, 8.0, 0.0, 0.3, 0.26)?;
    Joint::new(
        ElasticElement::QuasiAntagonistic(element),
        Inertias {
            j_theta: 0.3,
            j_q: 0.6,
            j_c: 0.003,
            j_r: 0.0,
            j_sigma: 0.002,
            gear_ratio: 100.0,
        },
        60.0,
    )
}

/// A series elastic actuator with a linear spring.
pub fn sea() -> Result<Joint> {
    Joint::new(
        ElasticElement::Linear(LinearSpring::new(300.0, 0.3)?),
        Inertias {
            j_theta: 0.3,
            j_q: 0.6,
            j_c: 0.0,
            j_r: 0.0,
            j_sigma: 0.0,
            gear_ratio: 100.0,
        },
        60.0,
    )
}

/// A built-in joint by name, or `None`.
pub fn by_name(name: &str) -> Option<Result<Joint>> {
    match name {
        "vs_joint" => Some(vs_joint()),
        "qa_joint" => Some(qa_joint()),
        "sea" => Some(sea()),
        _ => None,
    }
}
