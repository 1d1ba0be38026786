//! Reading a [`RigidBodyModel`] from URDF (parsed by the `urdf-rs` crate). Only
//! `<inertial>` and the joints' type, origin, axis, parent and child matter; meshes,
//! limits and the rest are ignored. Gravity is 9.81 m/s^2 along the base's -z.
//!
//! Links attached by fixed joints are merged into the moving body they hang from (their
//! mass, centre of mass and inertia added with the parallel-axis theorem); links fixed to
//! the base do not move and are dropped. A link moved by a joint must have an `<inertial>`;
//! a link fixed to a moving body may omit it (a massless frame, such as a tool flange).

use std::collections::{HashMap, HashSet};
use std::path::Path;

use super::error::UrdfError;
use super::model::{
    steiner, validate_mass_properties, MassProperties, RawJoint, RigidBodyModel, DEFAULT_GRAVITY,
};
use super::spatial::{rpy, M3, V3};

const SUPPORTED: [&str; 3] = ["revolute", "continuous", "fixed"];

impl RigidBodyModel {
    /// Reads a URDF file. Errors: [`UrdfError::File`] when it cannot be read, else as
    /// [`RigidBodyModel::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self, UrdfError> {
        let path = path.as_ref();
        let xml = std::fs::read_to_string(path).map_err(|e| UrdfError::File {
            path: path.display().to_string(),
            problem: e.to_string(),
        })?;
        Self::from_urdf_str(&xml)
    }

    /// Parses URDF text into a validated model; the error names the link or joint at fault.
    pub fn from_urdf_str(xml: &str) -> Result<Self, UrdfError> {
        let scan = prescan(xml)?;
        let robot = urdf_rs::read_from_string(xml).map_err(|e| UrdfError::Xml {
            problem: e.to_string(),
        })?;
        build(&robot, &scan)
    }
}

/// What urdf-rs does not tell: which links have an `<inertial>` (it defaults a missing one
/// to zeros) and the joint types as written (it rejects unknown ones as bad XML).
struct Scan {
    with_inertial: HashSet<String>,
}

fn prescan(xml: &str) -> Result<Scan, UrdfError> {
    let root: xml::Element = xml.parse().map_err(|e: xml::BuilderError| UrdfError::Xml {
        problem: e.to_string(),
    })?;
    if root.name != "robot" {
        return Err(UrdfError::Xml {
            problem: format!("the root element is <{}>, not <robot>", root.name),
        });
    }
    let mut with_inertial = HashSet::new();
    for link in root.get_children("link", None) {
        if link.get_child("inertial", None).is_some() {
            if let Some(name) = link.get_attribute("name", None) {
                with_inertial.insert(name.to_owned());
            }
        }
    }
    for joint in root.get_children("joint", None) {
        let name = joint.get_attribute("name", None).unwrap_or("?");
        let ty = joint
            .get_attribute("type", None)
            .unwrap_or("(no type attribute)");
        if !SUPPORTED.contains(&ty) {
            return Err(UrdfError::UnsupportedJointType {
                joint: name.to_owned(),
                joint_type: ty.to_owned(),
            });
        }
    }
    Ok(Scan { with_inertial })
}

/// A rigid pose: rotation (columns = child axes) and origin, in some body's frame.
#[derive(Clone, Copy)]
struct Pose {
    rot: M3,
    pos: V3,
}

impl Pose {
    const IDENTITY: Pose = Pose {
        rot: M3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: V3::new(0.0, 0.0, 0.0),
    };

    fn of(element: &str, p: &urdf_rs::Pose) -> Result<Pose, UrdfError> {
        check_finite(element, p.xyz.iter().chain(p.rpy.iter()))?;
        Ok(Pose {
            rot: rpy(p.rpy[0], p.rpy[1], p.rpy[2]),
            pos: V3::from(p.xyz.0),
        })
    }

    fn then(&self, child: &Pose) -> Pose {
        Pose {
            rot: self.rot * child.rot,
            pos: self.pos + self.rot * child.pos,
        }
    }
}

fn check_finite<'a>(element: &str, vals: impl Iterator<Item = &'a f64>) -> Result<(), UrdfError> {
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

/// Mass properties accumulated for one moving body: sum of m, m c and the inertias about
/// the body origin.
#[derive(Clone, Copy)]
struct Accum {
    mass: f64,
    first: V3,
    i_origin: M3,
}

fn build(robot: &urdf_rs::Robot, scan: &Scan) -> Result<RigidBodyModel, UrdfError> {
    let mut index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if index.insert(l.name.as_str(), i).is_some() {
            return Err(UrdfError::NotATree {
                element: l.name.clone(),
                problem: "two links have this name".into(),
            });
        }
    }
    // Parent joint of every link; children joints of every link, in file order.
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        let find = |link: &str| {
            index
                .get(link)
                .copied()
                .ok_or_else(|| UrdfError::UnknownLink {
                    joint: joint.name.clone(),
                    link: link.to_owned(),
                })
        };
        let p = find(&joint.parent.link)?;
        let c = find(&joint.child.link)?;
        if p == c {
            return Err(UrdfError::NotATree {
                element: joint.name.clone(),
                problem: "a kinematic loop: the joint's parent and child are the same link".into(),
            });
        }
        if parent_joint[c].is_some() {
            return Err(UrdfError::TwoParents {
                link: joint.child.link.clone(),
            });
        }
        parent_joint[c] = Some(j);
        children[p].push(j);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => return Err(loop_error(robot, &parent_joint, 0)),
        many => {
            let names: Vec<&str> = many.iter().map(|&l| robot.links[l].name.as_str()).collect();
            return Err(UrdfError::NotATree {
                element: names.join(", "),
                problem: "more than one root link (links not connected by joints)".into(),
            });
        }
    };

    // Depth-first from the root: every link gets its moving body (None = base) and its
    // pose in that body's frame; every moving joint becomes a JointSpec in tree order.
    let mut placed: Vec<Option<(Option<usize>, Pose)>> = vec![None; robot.links.len()];
    placed[root] = Some((None, Pose::IDENTITY));
    let mut specs: Vec<RawJoint> = Vec::new();
    let mut accum: Vec<Accum> = Vec::new();
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    while let Some(j) = stack.pop() {
        let joint = &robot.joints[j];
        let (p, c) = (
            index[joint.parent.link.as_str()],
            index[joint.child.link.as_str()],
        );
        let (body, pose) = placed[p].expect("parent placed before its children");
        let at = pose.then(&Pose::of(&joint.name, &joint.origin)?);
        match joint.joint_type {
            urdf_rs::JointType::Fixed => placed[c] = Some((body, at)),
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                check_finite(&joint.name, joint.axis.xyz.iter())?;
                if V3::from(joint.axis.xyz.0).norm() == 0.0 {
                    return Err(UrdfError::ZeroAxis {
                        joint: joint.name.clone(),
                    });
                }
                specs.push(RawJoint {
                    name: joint.name.clone(),
                    parent: body,
                    rot: at.rot,
                    pos: at.pos,
                    axis: joint.axis.xyz.0,
                    body: MassProperties {
                        mass: 0.0,
                        com: [0.0; 3],
                        inertia_com: [[0.0; 3]; 3],
                    },
                });
                accum.push(Accum {
                    mass: 0.0,
                    first: V3::zeros(),
                    i_origin: M3::zeros(),
                });
                placed[c] = Some((Some(specs.len() - 1), Pose::IDENTITY));
            }
            ref other => {
                return Err(UrdfError::UnsupportedJointType {
                    joint: joint.name.clone(),
                    joint_type: format!("{other:?}").to_lowercase(),
                })
            }
        }
        stack.extend(children[c].iter().rev().copied());
    }
    if let Some(l) = placed.iter().position(|p| p.is_none()) {
        return Err(loop_error(robot, &parent_joint, l));
    }

    // Mass properties of every link that moves, merged into its body.
    let is_body_link = |l: usize| {
        parent_joint[l].is_some_and(|j| robot.joints[j].joint_type != urdf_rs::JointType::Fixed)
    };
    for (l, link) in robot.links.iter().enumerate() {
        let Some((Some(b), pose)) = placed[l] else {
            continue;
        };
        let has = scan.with_inertial.contains(&link.name);
        if !has {
            if is_body_link(l) {
                return Err(UrdfError::MissingInertial {
                    link: link.name.clone(),
                });
            }
            continue;
        }
        let inr = &link.inertial;
        let i = &inr.inertia;
        let mp = MassProperties {
            mass: inr.mass.value,
            com: inr.origin.xyz.0,
            inertia_com: [
                [i.ixx, i.ixy, i.ixz],
                [i.ixy, i.iyy, i.iyz],
                [i.ixz, i.iyz, i.izz],
            ],
        };
        let massless = mp.mass == 0.0 && mp.inertia_com.iter().flatten().all(|&v| v == 0.0);
        if massless && !is_body_link(l) {
            continue;
        }
        validate_mass_properties(&link.name, &mp)?;
        // Inertial frame -> link frame -> body frame.
        let frame = pose.then(&Pose::of(&link.name, &inr.origin)?);
        let i_in = M3::from_fn(|r, c| mp.inertia_com[r][c]);
        let i_c = frame.rot * i_in * frame.rot.transpose();
        let a = &mut accum[b];
        a.mass += mp.mass;
        a.first += frame.pos * mp.mass;
        a.i_origin += i_c + steiner(mp.mass, &frame.pos);
    }
    for (spec, a) in specs.iter_mut().zip(&accum) {
        let com = if a.mass > 0.0 {
            a.first / a.mass
        } else {
            V3::zeros()
        };
        let i_c = a.i_origin - steiner(a.mass, &com);
        spec.body = MassProperties {
            mass: a.mass,
            com: com.into(),
            inertia_com: i_c.into(),
        };
    }
    RigidBodyModel::assemble(&robot.name, &specs, DEFAULT_GRAVITY)
}

/// The loop met by walking up the parent joints from link `start` (every link on the way
/// has a parent, else it would be placed): names its closing joint and its links.
fn loop_error(robot: &urdf_rs::Robot, parent_joint: &[Option<usize>], start: usize) -> UrdfError {
    let index: HashMap<&str, usize> = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();
    let mut path: Vec<usize> = Vec::new();
    let mut link = start;
    while !path.contains(&link) {
        path.push(link);
        match parent_joint[link] {
            Some(j) => link = index[robot.joints[j].parent.link.as_str()],
            None => break,
        }
    }
    let from = path.iter().position(|&l| l == link).unwrap_or(0);
    let cycle: Vec<&str> = path[from..]
        .iter()
        .rev()
        .map(|&l| robot.links[l].name.as_str())
        .collect();
    let joint = parent_joint[link].map_or(robot.name.as_str(), |j| robot.joints[j].name.as_str());
    UrdfError::NotATree {
        element: joint.to_owned(),
        problem: format!(
            "a kinematic loop through the links {} (no single root)",
            cycle.join(" -> ")
        ),
    }
}
