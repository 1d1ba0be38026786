//! Joint handles: a built-in joint of the core catalog, or one whose element is a spec
//! text (TOML, the core's `ElementSpec`: any element kind, no C struct per kind). A joint is
//! an immutable model; controllers and plants copy it at create time, so it may be
//! destroyed right after.

use crate::error::{fail, guard, Fail, VstStatus};
use crate::handle::{self, deref, deref_mut, handle, null_out, publish};
use crate::spec_text;
use core::ffi::{c_char, CStr};
use varistiff_core::spec::{ElementSpec, KindInfo, CAM_PROFILES, ELEMENT_KINDS};
use varistiff_core::{catalog, Inertias, Joint};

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

/// A joint model (opaque).
#[repr(C)]
pub struct VstJoint {
    magic: u64,
    pub(crate) joint: Joint,
}
handle!(VstJoint, 0x5653_544a_4f49_4e54, "joint");

/// The 1-based line of `text` where `key` is assigned (its first `key =`), if any.
fn line_of(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            l.trim_start()
                .strip_prefix(key)
                .is_some_and(|r| r.trim_start().starts_with('='))
        })
        .map(|i| i + 1)
}

/// Checks that every parameter of `table`'s kind listed as a number (the core's
/// `ELEMENT_KINDS` / `CAM_PROFILES`) is one, naming the key and its line: the spans of
/// the TOML parser do not reach inside the tagged spec.
fn check_numbers(text: &str, table: &toml::Table, kinds: &[KindInfo]) -> Result<(), Fail> {
    let kind = table.get("kind").and_then(|k| k.as_str()).unwrap_or("");
    let Some(info) = kinds.iter().find(|k| k.kind == kind) else {
        return Ok(()); // an unknown kind is the spec's own error, listing the valid ones
    };
    for p in info.params {
        let Some(v) = table.get(p.name) else { continue };
        let ok = match p.shape {
            "number" => v.is_integer() || v.is_float(),
            "table" => v.is_table(),
            _ => v
                .as_array()
                .is_some_and(|a| a.iter().all(|x| x.is_integer() || x.is_float())),
        };
        if !ok {
            let l = line_of(text, p.name).unwrap_or(0);
            let v = match v {
                toml::Value::String(s) => format!("{s:?}"),
                toml::Value::Boolean(b) => b.to_string(),
                other => format!("a {}", other.type_str()),
            };
            return Err(fail!(
                VstStatus::VST_ERR_INVALID_ARGUMENT,
                "element spec, line {l}: {} = {v} has the wrong type: {} required",
                p.name,
                if p.shape == "number" {
                    "a number is"
                } else if p.shape == "table" {
                    "a table is"
                } else {
                    "an array of numbers is"
                }
            ));
        }
    }
    Ok(())
}

/// The element spec in the TOML text `text`; errors are one line naming the key (and the
/// line of a syntax error).
fn parse_spec(text: &str) -> Result<ElementSpec, Fail> {
    let table = spec_text::table(text, "element spec")?;
    check_numbers(text, &table, &ELEMENT_KINDS)?;
    if let Some(prof) = table.get("profile").and_then(|p| p.as_table()) {
        check_numbers(text, prof, &CAM_PROFILES)?;
    }
    spec_text::typed(table, "element spec")
}

fn inertias_from(i: &VstInertias) -> Inertias {
    Inertias {
        j_theta: i.j_theta,
        j_q: i.j_q,
        j_c: i.j_c,
        j_r: i.j_r,
        j_sigma: i.j_sigma,
        gear_ratio: i.gear_ratio,
    }
}

fn publish_joint(out: *mut *mut VstJoint, joint: Joint) -> Result<(), Fail> {
    // SAFETY: `out` was checked by `null_out` in every caller.
    unsafe {
        publish(
            out,
            VstJoint {
                magic: <VstJoint as handle::Handle>::MAGIC,
                joint,
            },
        )
    }
}

/// Creates a joint whose elastic element is the NUL-terminated TOML text `element_spec`:
/// the `[element]` table of a joint file (docs/elements.md), e.g.
/// `kind = "quasi_antagonistic"\na = 15.0\nb = 8.0\nsigma_min = 0.0\nsigma_max = 0.3\n
/// phi_max = 0.2`; a cam roller's profile is a `[profile]` table with its own
/// `kind` (`circular_groove`, `polynomial`, `spline`). Every element kind of the core is
/// available without a C struct of its own. A missing or unknown key, a wrong type or an
/// unknown kind is `VST_ERR_INVALID_ARGUMENT` naming it; a value out of range the core's
/// typed error. `inertias`: the joint's inertias; `tau_theta_max`: the motor torque limit (N m, > 0).
/// Allocates.
#[no_mangle]
pub unsafe extern "C" fn vst_joint_create_from_spec(
    element_spec: *const c_char,
    inertias: *const VstInertias,
    tau_theta_max: f64,
    out: *mut *mut VstJoint,
) -> VstStatus {
    guard(|| unsafe {
        null_out(out)?;
        let text = spec_text::text(element_spec, "element_spec")?;
        let i = deref(inertias, "inertias")?;
        let element = parse_spec(text)?.build()?;
        let joint = Joint::new(element, inertias_from(i), tau_theta_max)?;
        publish_joint(out, joint)
    })
}

/// Creates a built-in joint of the core catalog by its NUL-terminated `name` (e.g.
/// "vs_joint"; `varistiff joints` lists them, an unknown name's error too). On success `*out` is the new handle; on failure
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
        publish_joint(out, joint)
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
