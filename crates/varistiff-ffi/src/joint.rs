//! Joint handles: a built-in joint of the core catalog, or one described by its
//! parameters. A joint is an immutable model; controllers and plants copy it at create
//! time, so it may be destroyed right after.

use crate::error::{fail, guard, Fail, VstStatus};
use crate::handle::{self, check_size, deref, deref_mut, handle, null_out, publish};
use core::ffi::{c_char, CStr};
use varistiff_core::elastic::{
    Bavs, CamProfile, CamRollerSpring, LinearSpring, QuasiAntagonistic, SinhAntagonistic,
};
use varistiff_core::{catalog, ElasticElement, Inertias, Joint};

/// An elastic element kind of [`VstJointParams`] (values of its `element` field).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VstElementKind {
    /// Linear spring: params [k (N m/rad, > 0), phi_max (rad, > 0)]; sigma is unused (0).
    VST_ELEMENT_LINEAR = 0,
    /// Cam roller with a circular-groove cam (VS-Joint): params [k (N/m), rho (m),
    /// contact radius (m), sigma_min (m), sigma_max (m), phi_max (rad)].
    VST_ELEMENT_CAM_ROLLER_CIRCULAR = 1,
    /// Quasi-antagonistic (19)-(20): params [a (N m), b (1/rad), sigma_min (rad),
    /// sigma_max (rad), phi_max (rad)].
    VST_ELEMENT_QUASI_ANTAGONISTIC = 2,
    /// Antagonistic sinh springs (qbmove): params [k (N m), a (1/rad), sigma_max (rad),
    /// deflection limit (rad)].
    VST_ELEMENT_SINH_ANTAGONISTIC = 3,
    /// BAVS: params [ka (N m), kb (N m), ke (1/rad), sigma_max (rad), deflection limit (rad)].
    VST_ELEMENT_BAVS = 4,
}

/// Inertias of the joint (kg m^2, link side of the gear; gear ratio dimensionless).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VstInertias {
    /// Motor inertia J_theta (> 0).
    pub j_theta: f64,
    /// Link inertia J_q (> 0).
    pub j_q: f64,
    /// Cam inertia J_c (>= 0, full model only).
    pub j_c: f64,
    /// Roller inertia J_r (>= 0, full model only).
    pub j_r: f64,
    /// Adjuster inertia J_sigma (>= 0).
    pub j_sigma: f64,
    /// Gear ratio (> 0).
    pub gear_ratio: f64,
}

/// A joint described by its parameters.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VstJointParams {
    /// Must be `sizeof(VstJointParams)`.
    pub struct_size: usize,
    /// A `VstElementKind` value.
    pub element: u32,
    /// The element's parameters, in the order of its `VstElementKind` (unused ones 0).
    pub element_params: [f64; 6],
    /// Inertias.
    pub inertias: VstInertias,
    /// Motor torque limit tau_theta_max (N m, > 0).
    pub tau_theta_max: f64,
}

/// A joint model (opaque).
#[repr(C)]
pub struct VstJoint {
    magic: u64,
    pub(crate) joint: Joint,
}
handle!(VstJoint, 0x5653_544a_4f49_4e54, "joint");

fn element_from(kind: u32, p: &[f64; 6]) -> Result<ElasticElement, Fail> {
    let e = match kind {
        0 => ElasticElement::Linear(LinearSpring::new(p[0], p[1])?),
        1 => {
            let profile = CamProfile::circular_groove(p[1], p[2])?;
            ElasticElement::CamRoller(CamRollerSpring::new(p[0], profile, p[3], p[4], p[5])?)
        }
        2 => {
            ElasticElement::QuasiAntagonistic(QuasiAntagonistic::new(p[0], p[1], p[2], p[3], p[4])?)
        }
        3 => ElasticElement::SinhAntagonistic(SinhAntagonistic::new(p[0], p[1], p[2], p[3])?),
        4 => ElasticElement::Bavs(Bavs::new(p[0], p[1], p[2], p[3], p[4])?),
        k => {
            return Err(fail!(
                VstStatus::VST_ERR_INVALID_ARGUMENT,
                "element = {k} is not a VstElementKind (0..=4)"
            ))
        }
    };
    Ok(e)
}

/// Creates a built-in joint of the core catalog by its NUL-terminated `name` ("vs_joint",
/// "qa_joint", "sea", "qbmove", "bavs"). On success `*out` is the new handle; on failure
/// `*out` is NULL. Allocates.
#[no_mangle]
pub unsafe extern "C" fn vst_joint_create_builtin(
    name: *const c_char,
    out: *mut *mut VstJoint,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        let name = deref(name, "name")?;
        let name = CStr::from_ptr(name)
            .to_str()
            .map_err(|_| fail!(VstStatus::VST_ERR_UNKNOWN_NAME, "joint name is not UTF-8"))?;
        let joint = catalog::by_name(name).ok_or_else(|| {
            fail!(
                VstStatus::VST_ERR_UNKNOWN_NAME,
                "joint {name:?} is unknown: valid are {}",
                catalog::JOINT_NAMES.join(", ")
            )
        })??;
        publish(
            out,
            VstJoint {
                magic: <VstJoint as handle::Handle>::MAGIC,
                joint,
            },
        )
    })
}

/// Creates a joint from `params` (validated by the core constructors). Allocates.
#[no_mangle]
pub unsafe extern "C" fn vst_joint_create(
    params: *const VstJointParams,
    out: *mut *mut VstJoint,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        let p = deref(params, "params")?;
        check_size::<VstJointParams>(p.struct_size, "VstJointParams")?;
        let element = element_from(p.element, &p.element_params)?;
        let i = p.inertias;
        let inertias = Inertias {
            j_theta: i.j_theta,
            j_q: i.j_q,
            j_c: i.j_c,
            j_r: i.j_r,
            j_sigma: i.j_sigma,
            gear_ratio: i.gear_ratio,
        };
        let joint = Joint::new(element, inertias, p.tau_theta_max)?;
        publish(
            out,
            VstJoint {
                magic: <VstJoint as handle::Handle>::MAGIC,
                joint,
            },
        )
    })
}

/// Destroys the joint `*joint` and sets `*joint` to NULL (`*joint` NULL: no-op).
#[no_mangle]
pub unsafe extern "C" fn vst_joint_destroy(joint: *mut *mut VstJoint) -> VstStatus {
    guard(|| unsafe { handle::destroy(joint) })
}

/// The adjuster position of a preset fraction `fraction` in [0, 1] (1 = stiffest end of the
/// sigma range, 0 the softest, linear in sigma): the mapping `varistiff simulate --preset`
/// uses.
#[no_mangle]
pub unsafe extern "C" fn vst_joint_sigma_from_fraction(
    joint: *const VstJoint,
    fraction: f64,
    sigma: *mut f64,
) -> VstStatus {
    guard(|| unsafe {
        let j = handle::get(joint)?;
        let out = deref_mut(sigma, "sigma")?;
        *out = j.joint.element().sigma_from_fraction(fraction)?;
        Ok(())
    })
}

/// The sigma range `[*sigma_min, *sigma_max]` and the stiffest end `*sigma_stiffest`.
#[no_mangle]
pub unsafe extern "C" fn vst_joint_sigma_range(
    joint: *const VstJoint,
    sigma_min: *mut f64,
    sigma_max: *mut f64,
    sigma_stiffest: *mut f64,
) -> VstStatus {
    guard(|| unsafe {
        let j = handle::get(joint)?;
        let (lo, hi) = j.joint.element().sigma_range();
        *deref_mut(sigma_min, "sigma_min")? = lo;
        *deref_mut(sigma_max, "sigma_max")? = hi;
        *deref_mut(sigma_stiffest, "sigma_stiffest")? = j.joint.element().sigma_stiffest();
        Ok(())
    })
}

/// Spring torque `*tau` (N m) and stiffness `*k_phi` (N m/rad) at deflection `phi` (rad,
/// inside [-phi_max(sigma), phi_max(sigma)]) and preset `sigma`.
#[no_mangle]
pub unsafe extern "C" fn vst_joint_spring(
    joint: *const VstJoint,
    phi: f64,
    sigma: f64,
    tau: *mut f64,
    k_phi: *mut f64,
) -> VstStatus {
    guard(|| unsafe {
        let j = handle::get(joint)?;
        let el = j.joint.element();
        crate::handle::finite("phi", phi)?;
        crate::handle::finite("sigma", sigma)?;
        let (lo, hi) = el.sigma_range();
        varistiff_core::error::in_range("sigma", sigma, lo, hi)?;
        let pm = el.phi_max(sigma);
        varistiff_core::error::in_range("phi", phi, -pm, pm)?;
        let ev = el.eval(phi, sigma);
        *deref_mut(tau, "tau")? = ev.tau;
        *deref_mut(k_phi, "k_phi")? = ev.k_phi;
        Ok(())
    })
}
