//! Errors of loading a rigid-body model (URDF or programmatic). Loading may allocate, so
//! these carry owned strings: the element (link or joint name, or the file) and the problem.

use core::fmt;

/// Why a rigid-body model could not be built. Each variant names the element.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file could not be read (missing, unreadable).
    File {
        /// The file's path.
        path: String,
        /// Why it could not be read.
        problem: String,
    },
    /// The text is not parseable XML or not a URDF `<robot>`.
    Xml {
        /// What the parser found.
        problem: String,
    },
    /// A link that moves has no `<inertial>`.
    MissingInertial {
        /// The link's name.
        link: String,
    },
    /// A link with zero or negative mass (kg).
    NonPositiveMass {
        /// The link's name.
        link: String,
        /// The mass given (kg).
        mass: f64,
    },
    /// A rotational inertia that is not positive definite or violates the triangle
    /// inequality of its principal moments.
    InvalidInertia {
        /// The link's name.
        link: String,
        /// Which condition fails.
        problem: String,
    },
    /// A joint type other than revolute, continuous or fixed.
    UnsupportedJointType {
        /// The joint's name.
        joint: String,
        /// The type attribute given.
        joint_type: String,
    },
    /// A joint whose axis has zero length.
    ZeroAxis {
        /// The joint's name.
        joint: String,
    },
    /// A joint naming a link that does not exist.
    UnknownLink {
        /// The joint's name.
        joint: String,
        /// The link name that does not exist.
        link: String,
    },
    /// A link that is the child of two joints.
    TwoParents {
        /// The link's name.
        link: String,
    },
    /// No single root link, or a kinematic loop (links unreachable from the root).
    NotATree {
        /// The link or joint where the problem shows.
        element: String,
        /// What is wrong with the tree.
        problem: String,
    },
    /// A number that is NaN or infinite (or otherwise invalid) in a link or joint.
    InvalidNumber {
        /// The link or joint holding the number.
        element: String,
        /// Which number, and why it is invalid.
        problem: String,
    },
}

impl UrdfError {
    /// The element the error is about: a link or joint name, or the file path.
    pub fn element(&self) -> &str {
        match self {
            UrdfError::File { path, .. } => path,
            UrdfError::Xml { .. } => "robot",
            UrdfError::MissingInertial { link }
            | UrdfError::NonPositiveMass { link, .. }
            | UrdfError::InvalidInertia { link, .. }
            | UrdfError::TwoParents { link } => link,
            UrdfError::UnsupportedJointType { joint, .. }
            | UrdfError::ZeroAxis { joint }
            | UrdfError::UnknownLink { joint, .. } => joint,
            UrdfError::NotATree { element, .. } | UrdfError::InvalidNumber { element, .. } => {
                element
            }
        }
    }

    /// What is wrong, in words (without the element).
    pub fn problem(&self) -> String {
        match self {
            UrdfError::File { problem, .. } => format!("cannot read the file: {problem}"),
            UrdfError::Xml { problem } => format!("not a parseable URDF: {problem}"),
            UrdfError::MissingInertial { .. } => "a moving link has no <inertial>".into(),
            UrdfError::NonPositiveMass { mass, .. } => format!("mass = {mass} kg must be > 0"),
            UrdfError::InvalidInertia { problem, .. } => format!("invalid inertia: {problem}"),
            UrdfError::UnsupportedJointType { joint_type, .. } => format!(
                "unsupported joint type '{joint_type}' (revolute, continuous and fixed are)"
            ),
            UrdfError::ZeroAxis { .. } => "the joint axis has zero length".into(),
            UrdfError::UnknownLink { link, .. } => format!("names an unknown link '{link}'"),
            UrdfError::TwoParents { .. } => "the link is the child of two joints".into(),
            UrdfError::NotATree { problem, .. } | UrdfError::InvalidNumber { problem, .. } => {
                problem.clone()
            }
        }
    }

    /// A short machine-readable kind, e.g. for the Python exception.
    pub fn kind(&self) -> &'static str {
        match self {
            UrdfError::File { .. } => "file",
            UrdfError::Xml { .. } => "xml",
            UrdfError::MissingInertial { .. } => "missing_inertial",
            UrdfError::NonPositiveMass { .. } => "non_positive_mass",
            UrdfError::InvalidInertia { .. } => "invalid_inertia",
            UrdfError::UnsupportedJointType { .. } => "unsupported_joint_type",
            UrdfError::ZeroAxis { .. } => "zero_axis",
            UrdfError::UnknownLink { .. } => "unknown_link",
            UrdfError::TwoParents { .. } => "two_parents",
            UrdfError::NotATree { .. } => "not_a_tree",
            UrdfError::InvalidNumber { .. } => "invalid_number",
        }
    }
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self {
            UrdfError::File { .. } => "file",
            UrdfError::Xml { .. } => "URDF",
            UrdfError::MissingInertial { .. }
            | UrdfError::NonPositiveMass { .. }
            | UrdfError::InvalidInertia { .. }
            | UrdfError::TwoParents { .. } => "link",
            UrdfError::UnsupportedJointType { .. }
            | UrdfError::ZeroAxis { .. }
            | UrdfError::UnknownLink { .. } => "joint",
            UrdfError::NotATree { .. } | UrdfError::InvalidNumber { .. } => "URDF element",
        };
        if let UrdfError::Xml { .. } = self {
            write!(f, "{what}: {}", self.problem())
        } else {
            write!(f, "{what} '{}': {}", self.element(), self.problem())
        }
    }
}

impl std::error::Error for UrdfError {}
