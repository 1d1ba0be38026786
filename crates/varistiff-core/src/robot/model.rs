//! The robot model: rigid-body links plus one VSA transmission per joint.

use crate::dynamics::{EndStop, ModelKind, Plant, PlantParams};
use crate::error::{Result, VsaError};
use crate::joint::Joint;
use crate::rigid::{crba_diagonal, potential_energy, RigidBodyData, RigidBodyModel};

/// A robot: a rigid-body tree whose every actuated joint is driven through a VSA.
/// Immutable once built; the state lives in [`super::RobotData`].
#[derive(Clone, Debug)]
pub struct Robot {
    pub(super) rigid: RigidBodyModel,
    pub(super) transmissions: Vec<Plant>,
    pub(super) model: ModelKind,
    /// Gravity potential at q = 0 (J), subtracted so that E_pot(q = 0) is the springs' alone
    /// (for a hanging one-link arm, the single joint's V_grav = m g l (1 - cos q)).
    pub(super) v_grav_zero: f64,
}

impl Robot {
    /// A robot from its links and one joint per actuated rigid-body joint, all with the
    /// same plant parameters `params`. The link inertia and gravity come from `rigid`: each
    /// joint's own `J_q` is not used, and `params.gravity` must be `Gravity::None`
    /// (`VsaError::Invalid` naming "gravity" otherwise). `joints.len()` must equal
    /// `rigid.nv()` (`VsaError::Invalid` naming "joints").
    pub fn new(rigid: RigidBodyModel, joints: Vec<Joint>, params: PlantParams) -> Result<Self> {
        let per_joint = joints.into_iter().map(|j| (j, params)).collect();
        Self::with_params(rigid, per_joint)
    }

    /// A robot whose joints have each their own plant parameters (dissipation, adjuster,
    /// end stop). Every joint must use the same [`ModelKind`] (`VsaError::Invalid` naming
    /// "model"). A joint without an end stop of its own gets the default stop
    /// ([`EndStop::default_for`]) critically damped for its link's inertia M_ii at q = 0
    /// (with its motor's J_theta), not for the joint's own `J_q`.
    pub fn with_params(rigid: RigidBodyModel, joints: Vec<(Joint, PlantParams)>) -> Result<Self> {
        if joints.len() != rigid.nv() {
            return Err(VsaError::Invalid {
                name: "joints",
                value: joints.len() as f64,
                valid: "one joint per actuated joint of the robot (the URDF's revolute joints)",
            });
        }
        let model = joints.first().map_or(ModelKind::Reduced, |(_, p)| p.model);
        let mut data = RigidBodyData::new(&rigid);
        let zeros = vec![0.0; rigid.nv()];
        let mut m_ii = vec![0.0; rigid.nv()];
        crba_diagonal(&rigid, &mut data, &zeros, &mut m_ii)?;
        let mut transmissions = Vec::with_capacity(joints.len());
        for ((joint, mut params), &m_link) in joints.into_iter().zip(&m_ii) {
            if params.gravity.scale() != 0.0 {
                return Err(VsaError::Invalid {
                    name: "gravity",
                    value: params.gravity.scale(),
                    valid: "must be None in a robot's joint: gravity comes from the URDF",
                });
            }
            if params.model != model {
                return Err(VsaError::Invalid {
                    name: "model",
                    value: 0.0,
                    valid: "every joint of a robot must use the same model (full or reduced)",
                });
            }
            if params.end_stop.is_none() {
                // the default stop is critically damped for the deflection's inertia; in a
                // robot the link's is M_ii, not the joint's own J_q (arm7's wrist: 2.4e-4
                // against 0.25 kg m^2, a 32x overdamped stop whose fast mode, -4.6e5 1/s,
                // RK4 at 10 kHz cannot integrate). M_ii at q = 0: the stop is fixed.
                let j_theta = joint.inertias().j_theta;
                let j_red = j_theta * m_link / (j_theta + m_link);
                if j_red.is_finite() && j_red > 0.0 {
                    params.end_stop = Some(EndStop::default_for(joint.element(), j_red));
                }
            }
            transmissions.push(Plant::new(joint, params)?);
        }
        let v_grav_zero = potential_energy(&rigid, &mut data, &zeros)?;
        Ok(Self {
            rigid,
            transmissions,
            model,
            v_grav_zero,
        })
    }

    /// Number of joints n.
    pub fn n(&self) -> usize {
        self.transmissions.len()
    }
    /// The rigid-body model.
    pub fn rigid(&self) -> &RigidBodyModel {
        &self.rigid
    }
    /// Joint `i`'s transmission (its element, motor, adjuster, dissipation, end stop).
    pub fn transmission(&self, i: usize) -> &Plant {
        &self.transmissions[i]
    }
    /// All transmissions, in joint order.
    pub fn transmissions(&self) -> &[Plant] {
        &self.transmissions
    }
    /// Full or reduced equations.
    pub fn model(&self) -> ModelKind {
        self.model
    }
    /// Length of the integrated state `[theta, q, sigma, dtheta, dq, dsigma, E_diss, W_in]`
    /// (each block n long): 6 n + 2.
    pub fn state_len(&self) -> usize {
        6 * self.n() + 2
    }
}
