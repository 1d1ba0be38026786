//! Helpers shared by the test files: the last error message, and the two-link arm of QA
//! joints through the ABI.

use std::ffi::{CStr, CString};
use std::ptr::null_mut;

use varistiff::error::{vst_last_error_message, VstStatus};
use varistiff::joint::{vst_joint_create_builtin, VstJoint};
use varistiff::robot::{vst_robot_create, VstRobot};

/// planar_2r's URDF (the arm of the robot tests).
pub(crate) const PLANAR_2R: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../python/varistiff/data/robots/planar_2r.urdf"
);

/// The thread's last error message (read it before the next call, which clears it).
pub(crate) fn last_message() -> String {
    let mut buf = [0 as core::ffi::c_char; 512];
    unsafe { vst_last_error_message(buf.as_mut_ptr(), buf.len()) };
    unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_string_lossy()
        .into_owned()
}

/// planar_2r with a QA joint on both links, reduced model: (the joint, the robot).
///
/// # Safety
/// The caller destroys both handles.
pub(crate) unsafe fn planar_2r_qa() -> (*mut VstJoint, *mut VstRobot) {
    let (mut joint, mut robot) = (null_mut(), null_mut());
    unsafe {
        assert_eq!(
            vst_joint_create_builtin(c"qa_joint".as_ptr(), &mut joint),
            VstStatus::VST_OK
        );
        let joints = [joint as *const VstJoint; 2];
        let path = CString::new(PLANAR_2R).unwrap();
        assert_eq!(
            vst_robot_create(path.as_ptr(), joints.as_ptr(), 2, 0, &mut robot),
            VstStatus::VST_OK
        );
    }
    (joint, robot)
}
