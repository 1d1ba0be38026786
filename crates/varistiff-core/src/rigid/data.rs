//! The preallocated workspace of the rigid-body algorithms: per-body transforms,
//! velocities, accelerations, forces and articulated-body quantities. Sized once by
//! [`RigidBodyData::new`]; the algorithms only overwrite it.

use super::model::RigidBodyModel;
use super::rnea_pair::PairBody;
use super::spatial::{Force, Inertia6, Motion, RigidInertia, Transform, M3, V3};

/// Workspace for one [`RigidBodyModel`] (use it only with the model it was made for;
/// a model with another nv gives a length error).
#[derive(Clone, Debug)]
pub struct RigidBodyData {
    /// Parent body -> body i at the current q.
    pub(crate) x: Vec<Transform>,
    pub(crate) v: Vec<Motion>,
    pub(crate) a: Vec<Motion>,
    pub(crate) f: Vec<Force>,
    /// Composite (CRBA) or articulated (ABA) inertia of body i's subtree.
    pub(crate) inertia: Vec<Inertia6>,
    /// Composite rigid-body inertias in compact form (`crba_diagonal`).
    pub(crate) rigid_c: Vec<RigidInertia>,
    /// ABA: bias force, U = I^A S, 1/D, u and the velocity-product acceleration c.
    pub(crate) bias: Vec<Force>,
    pub(crate) u_col: Vec<Force>,
    pub(crate) d_inv: Vec<f64>,
    pub(crate) u: Vec<f64>,
    pub(crate) c: Vec<Motion>,
    /// World (base) frame: body rotation (columns = body axes), origin, joint axis,
    /// subtree first moment sum m c (kg m) and subtree mass (kg).
    pub(crate) rot_w: Vec<M3>,
    pub(crate) pos_w: Vec<V3>,
    pub(crate) axis_w: Vec<V3>,
    pub(crate) first_w: Vec<V3>,
    pub(crate) mass_sub: Vec<f64>,
    pub(crate) lever: Vec<V3>,
    /// Motion subspace of joint i in the world frame at the base origin.
    pub(crate) s_w: Vec<Motion>,
    /// The model instance and q (bitwise) of the world kinematics above, and whether the
    /// subtree moments were computed for them: algorithms called at the same q (g(q_d),
    /// dg/dq(q_d) and RNEA at q_d in one control step) compute them once.
    pub(crate) world_key: Option<u64>,
    pub(crate) world_q: Vec<f64>,
    pub(crate) moments_fresh: bool,
    /// The model instance and q of the last full evaluation of the world kinematics and
    /// its joint sines and cosines: the base of `kinematics::update_world_near`.
    pub(crate) trig_key: Option<u64>,
    /// Whether full evaluations keep that base (set by the first near evaluation).
    pub(crate) keep_trig: bool,
    pub(crate) trig_q: Vec<f64>,
    pub(crate) sin_q: Vec<f64>,
    pub(crate) cos_q: Vec<f64>,
    /// Both configurations of `rnea_near_pair`, per body.
    pub(crate) pair: Vec<PairBody>,
}

impl RigidBodyData {
    /// A workspace sized for `model`.
    pub fn new(model: &RigidBodyModel) -> Self {
        let n = model.nv();
        RigidBodyData {
            x: vec![Transform::IDENTITY; n],
            v: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            f: vec![Force::ZERO; n],
            inertia: vec![Inertia6::ZERO; n],
            rigid_c: vec![RigidInertia::ZERO; n],
            bias: vec![Force::ZERO; n],
            u_col: vec![Force::ZERO; n],
            d_inv: vec![0.0; n],
            u: vec![0.0; n],
            c: vec![Motion::ZERO; n],
            rot_w: vec![M3::identity(); n],
            pos_w: vec![V3::zeros(); n],
            axis_w: vec![V3::zeros(); n],
            first_w: vec![V3::zeros(); n],
            mass_sub: vec![0.0; n],
            lever: vec![V3::zeros(); n],
            s_w: vec![Motion::ZERO; n],
            world_key: None,
            world_q: vec![0.0; n],
            moments_fresh: false,
            trig_key: None,
            keep_trig: false,
            trig_q: vec![0.0; n],
            sin_q: vec![0.0; n],
            cos_q: vec![0.0; n],
            pair: vec![PairBody::default(); n],
        }
    }

    /// The number of joints this workspace is sized for.
    pub fn nv(&self) -> usize {
        self.x.len()
    }
}
