//! The rigid-body model: a kinematic tree of revolute joints on a fixed base, with one
//! rigid body per joint (links attached by fixed joints are merged into it at load time).
//! Immutable and validated; the algorithms read it, [`super::RigidBodyData`] is their
//! workspace.

use super::error::UrdfError;
use super::spatial::{rpy, skew, Inertia6, Transform, M3, V3};

/// Default gravitational acceleration in the base frame (m/s^2): 9.81 along -z.
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// One moving body of the tree, in its joint's frame (the URDF child link frame).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Body {
    /// Parent body index, `None` for the fixed base. Always smaller than this index.
    pub parent: Option<usize>,
    /// Parent body frame -> this joint's frame at q = 0.
    pub x_tree: Transform,
    /// Unit joint axis in this body's frame.
    pub axis: V3,
    /// Spatial inertia in this body's frame.
    pub inertia: Inertia6,
    /// Mass (kg) and first moment m c (kg m, body frame), for gravity.
    pub mass: f64,
    pub first_moment: V3,
    /// Centre of mass (m) and inertia about it (kg m^2), body frame.
    pub com: V3,
    pub i_com: M3,
    /// Joint frame axes in the parent body frame (x_tree.e transposed).
    pub rot_tree: M3,
    /// rot_tree [axis]x, rot_tree [axis]x^2 and rot_tree axis: the joint's rotation in the
    /// parent frame is rot_tree (1 + sin q K + (1 - cos q) K^2) (Rodrigues).
    pub tk: M3,
    pub tk2: M3,
    pub t_axis: V3,
    /// i_com = i_min 1 + sum_l u_l u_l' (from its eigen-decomposition, u_l = the other two
    /// principal axes scaled by sqrt(lambda_l - i_min)): then R i_com R' = i_min 1 +
    /// sum_l (R u_l)(R u_l)', two matrix-vector products instead of two matrix products.
    pub i_min: f64,
    pub i_aniso: [V3; 2],
}

impl Body {
    pub(crate) fn new(
        parent: Option<usize>,
        x_tree: Transform,
        axis: V3,
        mass: f64,
        com: V3,
        i_com: M3,
    ) -> Self {
        let h = com * mass;
        let k = skew(&axis);
        let rot_tree = x_tree.e.transpose();
        let (i_min, i_aniso) = split_isotropic(&i_com);
        Body {
            parent,
            x_tree,
            axis,
            inertia: Inertia6::rigid(mass, &h, &(i_com + steiner(mass, &com))),
            mass,
            first_moment: h,
            com,
            i_com,
            rot_tree,
            tk: rot_tree * k,
            tk2: rot_tree * k * k,
            t_axis: rot_tree * axis,
            i_min,
            i_aniso,
        }
    }
}

/// Splits a symmetric inertia into `i_min 1 + u_1 u_1' + u_2 u_2'` (see `Body::i_aniso`).
fn split_isotropic(i_com: &M3) -> (f64, [V3; 2]) {
    let eig = nalgebra::SymmetricEigen::new(*i_com);
    let lam = eig.eigenvalues;
    let k = lam.imin();
    let (i1, i2) = ((k + 1) % 3, (k + 2) % 3);
    let scaled = |l: usize| eig.eigenvectors.column(l) * (lam[l] - lam[k]).max(0.0).sqrt();
    (lam[k], [scaled(i1), scaled(i2)])
}

/// Mass properties of one body as the user gives them: mass `mass` (kg, > 0), centre of
/// mass `com` (m, body frame) and rotational inertia `inertia_com` about the centre of
/// mass, axes parallel to the body frame (kg m^2, symmetric positive definite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Mass (kg, > 0).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: [f64; 3],
    /// Rotational inertia about the centre of mass, body-frame axes (kg m^2, symmetric
    /// positive definite).
    pub inertia_com: [[f64; 3]; 3],
}

/// One revolute joint and the body it moves, for [`RigidBodyModel::from_joints`].
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// Joint name (unique).
    pub name: String,
    /// Index of the parent joint in the list (which must come earlier), `None` for the base.
    pub parent: Option<usize>,
    /// Joint frame origin in the parent body frame (m) and its roll-pitch-yaw (rad), as a
    /// URDF `<origin>`.
    pub origin_xyz: [f64; 3],
    /// Roll, pitch, yaw of the joint frame relative to the parent body frame (rad).
    pub origin_rpy: [f64; 3],
    /// Joint axis in the joint frame (any non-zero length).
    pub axis: [f64; 3],
    /// Mass properties of the moved body, in the joint frame.
    pub body: MassProperties,
}

/// A joint with its frame as a rotation matrix (columns = joint axes in the parent body
/// frame) and origin, as the URDF loader produces it.
pub(crate) struct RawJoint {
    pub name: String,
    pub parent: Option<usize>,
    pub rot: M3,
    pub pos: V3,
    pub axis: [f64; 3],
    pub body: MassProperties,
}

/// A validated kinematic tree of revolute joints: the rigid-body part of a robot.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBodyModel {
    pub(crate) name: String,
    pub(crate) joint_names: Vec<String>,
    pub(crate) bodies: Vec<Body>,
    pub(crate) gravity: [f64; 3],
    /// Which instance this is, for the workspace's kinematics cache (clones share it).
    pub(crate) instance: InstanceId,
}

/// The identity of a model instance: the key under which a [`super::RigidBodyData`]
/// keeps the world kinematics of its last q. Not part of a model's value: any two compare
/// equal. Clones share it (their bodies are the same).
#[derive(Clone, Copy, Debug)]
pub(crate) struct InstanceId(pub(crate) u64);

impl InstanceId {
    pub(crate) fn next() -> Self {
        use std::sync::atomic::{AtomicU64, Ordering};
        static NEXT: AtomicU64 = AtomicU64::new(1);
        Self(NEXT.fetch_add(1, Ordering::Relaxed))
    }
}

impl PartialEq for InstanceId {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl RigidBodyModel {
    /// Number of revolute (and continuous) joints: the degrees of freedom, length of q.
    pub fn nv(&self) -> usize {
        self.bodies.len()
    }

    /// Robot name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Actuated joint names in q order (tree order, parents before children).
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Gravitational acceleration in the base frame (m/s^2), default `[0, 0, -9.81]`.
    pub fn gravity(&self) -> [f64; 3] {
        self.gravity
    }

    /// The same model with another gravity vector (m/s^2, base frame; any finite value,
    /// `[0, 0, 0]` switches gravity off).
    pub fn with_gravity(&self, g: [f64; 3]) -> Self {
        let mut m = self.clone();
        m.gravity = g;
        m
    }

    /// Parent joint index of joint `i` (`None`: attached to the base). Panics if i >= nv.
    pub fn parent(&self, i: usize) -> Option<usize> {
        self.bodies[i].parent
    }

    /// Mass of body `i` (kg), including links fixed to it. Panics if i >= nv.
    pub fn body_mass(&self, i: usize) -> f64 {
        self.bodies[i].mass
    }

    /// Builds a model from joints given in tree order (each parent before its children).
    pub fn from_joints(
        name: &str,
        joints: &[JointSpec],
        gravity: [f64; 3],
    ) -> Result<Self, UrdfError> {
        if let Some(bad) = gravity.iter().find(|g| !g.is_finite()) {
            return Err(UrdfError::InvalidNumber {
                element: "gravity".into(),
                problem: format!("gravity component {bad} is not finite"),
            });
        }
        let raw = joints
            .iter()
            .map(|j| {
                let vals = j.origin_xyz.iter().chain(&j.origin_rpy);
                finite_all(&j.name, vals)?;
                let [r, p, y] = j.origin_rpy;
                Ok(RawJoint {
                    name: j.name.clone(),
                    parent: j.parent,
                    rot: rpy(r, p, y),
                    pos: V3::from(j.origin_xyz),
                    axis: j.axis,
                    body: j.body,
                })
            })
            .collect::<Result<Vec<_>, UrdfError>>()?;
        Self::assemble(name, &raw, gravity)
    }

    /// Validates and assembles joints given with their frame rotation and origin.
    pub(crate) fn assemble(
        name: &str,
        joints: &[RawJoint],
        gravity: [f64; 3],
    ) -> Result<Self, UrdfError> {
        let mut bodies = Vec::with_capacity(joints.len());
        let mut names: Vec<String> = Vec::with_capacity(joints.len());
        for (i, j) in joints.iter().enumerate() {
            if names.contains(&j.name) {
                return Err(UrdfError::NotATree {
                    element: j.name.clone(),
                    problem: "two joints have this name".into(),
                });
            }
            if let Some(p) = j.parent {
                if p >= i {
                    return Err(UrdfError::NotATree {
                        element: j.name.clone(),
                        problem: format!("parent index {p} does not come before joint {i}"),
                    });
                }
            }
            finite_all(
                &j.name,
                j.axis.iter().chain(j.rot.iter()).chain(j.pos.iter()),
            )?;
            let axis = V3::from(j.axis);
            let len = axis.norm();
            if len == 0.0 {
                return Err(UrdfError::ZeroAxis {
                    joint: j.name.clone(),
                });
            }
            let x_tree = Transform::from_pose(&j.rot, &j.pos);
            validate_mass_properties(&j.name, &j.body)?;
            let com = V3::from(j.body.com);
            let i_com = M3::from_fn(|r, k| j.body.inertia_com[r][k]);
            bodies.push(Body::new(
                j.parent,
                x_tree,
                axis / len,
                j.body.mass,
                com,
                i_com,
            ));
            names.push(j.name.clone());
        }
        Ok(RigidBodyModel {
            name: name.to_owned(),
            joint_names: names,
            bodies,
            gravity,
            instance: InstanceId::next(),
        })
    }

    /// One revolute joint about the base y axis carrying a link whose centre of mass hangs
    /// `l` (m, >= 0) below the axis at q = 0, of mass `mass` (kg, >= 0) and total inertia
    /// about the axis `j_q` (kg m^2, >= mass l^2, > 0). Gravity 9.81 m/s^2 along -z gives
    /// the pendulum g(q) = m g l sin q, V(q) = -m g l cos q (+ m g l for the paper's zero).
    /// The inertia about the centre of mass is isotropic, j_q - m l^2.
    pub fn single_link(name: &str, mass: f64, l: f64, j_q: f64) -> Result<Self, UrdfError> {
        let bad = |problem: String| UrdfError::InvalidNumber {
            element: "link".into(),
            problem,
        };
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(bad(format!("mass = {mass} kg must be finite and >= 0")));
        }
        if !(l.is_finite() && l >= 0.0) {
            return Err(bad(format!("l = {l} m must be finite and >= 0")));
        }
        let j_c = j_q - mass * l * l;
        if !(j_q.is_finite() && j_q > 0.0 && j_c >= 0.0) {
            return Err(bad(format!(
                "J_q = {j_q} kg m^2 must be finite, > 0 and >= m l^2 = {}",
                mass * l * l
            )));
        }
        let com = V3::new(0.0, 0.0, -l);
        Ok(RigidBodyModel {
            name: name.to_owned(),
            joint_names: vec!["joint".to_owned()],
            bodies: vec![Body::new(
                None,
                Transform::IDENTITY,
                V3::y(),
                mass,
                com,
                M3::identity() * j_c,
            )],
            gravity: DEFAULT_GRAVITY,
            instance: InstanceId::next(),
        })
    }
}

/// m (|c|^2 1 - c c'): the parallel-axis term moving an inertia from the centre of mass to
/// the frame origin.
pub(crate) fn steiner(m: f64, c: &V3) -> M3 {
    (M3::identity() * c.norm_squared() - c * c.transpose()) * m
}

fn finite_all<'a>(element: &str, vals: impl Iterator<Item = &'a f64>) -> Result<(), UrdfError> {
    for v in vals {
        if !v.is_finite() {
            return Err(UrdfError::InvalidNumber {
                element: element.to_owned(),
                problem: format!("{v} is not a finite number"),
            });
        }
    }
    Ok(())
}

/// Checks mass > 0 and a symmetric positive definite inertia obeying the triangle
/// inequality (each principal moment at most the sum of the other two).
pub(crate) fn validate_mass_properties(link: &str, p: &MassProperties) -> Result<(), UrdfError> {
    let flat = p.inertia_com.iter().flatten();
    finite_all(link, p.com.iter().chain(flat).chain([p.mass].iter()))?;
    if p.mass <= 0.0 {
        return Err(UrdfError::NonPositiveMass {
            link: link.to_owned(),
            mass: p.mass,
        });
    }
    let i = M3::from_fn(|r, c| p.inertia_com[r][c]);
    let scale = i.abs().max();
    if (i - i.transpose()).abs().max() > 1e-12 * scale {
        return Err(UrdfError::InvalidInertia {
            link: link.to_owned(),
            problem: "not symmetric".into(),
        });
    }
    let eig = i.symmetric_eigen().eigenvalues;
    let (lo, hi) = (eig.min(), eig.max());
    if lo.is_nan() || lo <= 0.0 {
        return Err(UrdfError::InvalidInertia {
            link: link.to_owned(),
            problem: format!(
                "not positive definite (principal moments {:.6e}, {:.6e}, {:.6e} kg m^2)",
                eig[0], eig[1], eig[2]
            ),
        });
    }
    let sum = eig.sum();
    // hi <= sum - hi, allowing rounding for a flat plate (equality).
    if hi > sum - hi + 1e-9 * sum {
        return Err(UrdfError::InvalidInertia {
            link: link.to_owned(),
            problem: format!(
                "principal moments {:.6e}, {:.6e}, {:.6e} kg m^2 violate the triangle \
                 inequality (largest > sum of the others)",
                eig[0], eig[1], eig[2]
            ),
        });
    }
    Ok(())
}
