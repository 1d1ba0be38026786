//! Every bad URDF gives its own typed UrdfError naming the element and the problem.

use crate::rigid_common;

use rigid_common::data_dir;
use varistiff_core::rigid::{RigidBodyModel, UrdfError};

fn load_bad(name: &str) -> UrdfError {
    let path = data_dir().join("bad").join(format!("{name}.urdf"));
    RigidBodyModel::from_urdf_file(&path).expect_err(name)
}

#[test]
fn missing_inertial_names_the_link() {
    let e = load_bad("missing_inertial");
    assert_eq!(
        e,
        UrdfError::MissingInertial {
            link: "fore".into()
        }
    );
    assert_eq!(
        e.to_string(),
        "link 'fore': a moving link has no <inertial>"
    );
}

#[test]
fn zero_and_negative_mass() {
    for (file, mass) in [("zero_mass", 0.0), ("negative_mass", -1.5)] {
        let e = load_bad(file);
        assert_eq!(
            e,
            UrdfError::NonPositiveMass {
                link: "fore".into(),
                mass
            }
        );
        assert!(e.to_string().contains("must be > 0"), "{e}");
    }
}

#[test]
fn non_positive_definite_and_triangle_inequality() {
    let e = load_bad("non_pd_inertia");
    assert!(
        matches!(&e, UrdfError::InvalidInertia { link, problem }
        if link == "fore" && problem.contains("positive definite")),
        "{e}"
    );
    let e = load_bad("triangle_inertia");
    assert!(
        matches!(&e, UrdfError::InvalidInertia { link, problem }
        if link == "fore" && problem.contains("triangle")),
        "{e}"
    );
}

#[test]
fn unsupported_joint_types() {
    for (file, joint, ty) in [
        ("prismatic", "slide", "prismatic"),
        ("floating", "free", "floating"),
    ] {
        let e = load_bad(file);
        assert_eq!(
            e,
            UrdfError::UnsupportedJointType {
                joint: joint.into(),
                joint_type: ty.into()
            }
        );
        assert_eq!(e.element(), joint);
        assert!(e.to_string().contains("unsupported joint type"), "{e}");
    }
}

#[test]
fn loops_and_roots() {
    let e = load_bad("loop");
    assert!(
        matches!(&e, UrdfError::NotATree { element, problem }
        if element == "closing" && problem.contains("loop")),
        "{e}"
    );
    let e = load_bad("detached_loop");
    assert!(
        matches!(&e, UrdfError::NotATree { problem, .. }
        if problem.contains("loop") && problem.contains("upper") && problem.contains("fore")),
        "{e}"
    );
    assert!(["elbow", "back"].contains(&e.element()), "{e}");
    let e = load_bad("two_roots");
    assert!(
        matches!(&e, UrdfError::NotATree { element, problem }
        if element == "base, upper" && problem.contains("more than one root")),
        "{e}"
    );
    assert_eq!(
        load_bad("two_parents"),
        UrdfError::TwoParents {
            link: "fore".into()
        }
    );
}

#[test]
fn unknown_link_and_zero_axis() {
    assert_eq!(
        load_bad("unknown_link"),
        UrdfError::UnknownLink {
            joint: "elbow".into(),
            link: "forearm".into()
        }
    );
    assert_eq!(
        load_bad("zero_axis"),
        UrdfError::ZeroAxis {
            joint: "elbow".into()
        }
    );
}

#[test]
fn non_finite_numbers() {
    let e = load_bad("nan_mass");
    assert!(
        matches!(&e, UrdfError::InvalidNumber { element, .. } if element == "fore"),
        "{e}"
    );
}

#[test]
fn not_xml_and_missing_file() {
    assert!(matches!(load_bad("not_xml"), UrdfError::Xml { .. }));
    assert!(matches!(
        RigidBodyModel::from_urdf_str("<robot name='x'><link name='a'/></robo>"),
        Err(UrdfError::Xml { .. })
    ));
    assert!(matches!(
        RigidBodyModel::from_urdf_str("<model name='x'/>"),
        Err(UrdfError::Xml { .. })
    ));
    let e = load_bad("does_not_exist");
    assert!(matches!(&e, UrdfError::File { path, .. } if path.ends_with("does_not_exist.urdf")));
    assert!(e.to_string().starts_with("file '"), "{e}");
}

#[test]
fn every_error_is_a_std_error_with_element_and_problem() {
    let names = [
        "missing_inertial",
        "zero_mass",
        "negative_mass",
        "non_pd_inertia",
        "triangle_inertia",
        "prismatic",
        "floating",
        "loop",
        "detached_loop",
        "two_parents",
        "two_roots",
        "unknown_link",
        "zero_axis",
        "nan_mass",
        "not_xml",
    ];
    for n in names {
        let e = load_bad(n);
        let boxed: Box<dyn std::error::Error> = Box::new(e.clone());
        assert!(!boxed.to_string().is_empty());
        assert!(!e.element().is_empty() && !e.problem().is_empty(), "{n}");
        assert!(!e.kind().is_empty());
    }
}

#[test]
fn fixed_link_without_inertial_is_a_massless_frame() {
    // planar_2r's "tip" and arm7's "flange" have no <inertial>; they load.
    assert_eq!(rigid_common::builtin("planar_2r").nv(), 2);
    assert_eq!(rigid_common::builtin("arm7").nv(), 7);
}

#[test]
fn fixed_links_merge_into_their_body() {
    let m = rigid_common::test_model("branched");
    assert_eq!(
        m.joint_names(),
        [
            "torso_yaw",
            "left_shoulder",
            "left_elbow",
            "right_shoulder",
            "right_elbow"
        ]
    );
    assert_eq!(m.parent(0), None);
    assert_eq!(m.parent(1), Some(0));
    assert_eq!(m.parent(2), Some(1));
    assert_eq!(m.parent(3), Some(0));
    // torso (4.0) + shoulder plate (0.7); the pedestal is fixed to the world and dropped.
    assert!((m.body_mass(0) - 4.7).abs() < 1e-15);
}

#[test]
#[ignore = "prints the messages for a human to read"]
fn print_messages() {
    for entry in std::fs::read_dir(data_dir().join("bad")).unwrap() {
        let p = entry.unwrap().path();
        println!(
            "{}: {}",
            p.display(),
            RigidBodyModel::from_urdf_file(&p).unwrap_err()
        );
    }
}
