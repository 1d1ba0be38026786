//! The transmission's forces at a given state, for simulators that integrate the link side
//! themselves (the MuJoCo actuator plugin): the core's `Plant::transmission`, the same
//! terms the single joint and the robot integrate, with the plant's losses and end stop.

use crate::error::{fail, guard, VstStatus};
use crate::handle::{self, check_size, deref, deref_mut, finite};
use crate::plant::VstPlant;
use crate::types::VstState;
use varistiff_core::dynamics::{Inputs, ModelKind, State};

/// The transmission's forces at one state ([`vst_plant_transmission`]). The reduced model
/// (6)-(7) per joint is then `J_theta ddtheta = f_theta` on the motor side and
/// `f_q` (N m) acting on the link, next to the link's own inertia and gravity.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VstTransmission {
    /// Must be `sizeof(VstTransmission)`.
    pub struct_size: usize,
    /// Motor-side force tau_m - F_theta - tau(phi, sigma) (N m, end stop included).
    pub f_theta: f64,
    /// Link-side force tau_ext - F_q + tau(phi, sigma) (N m, end stop included).
    pub f_q: f64,
    /// The applied (saturated) motor torque tau_m (N m).
    pub tau_m: f64,
    /// Motor inertia J_theta (kg m^2, link side of the gear).
    pub j_theta: f64,
    /// Spring (and end-stop) potential V(phi, sigma) (J).
    pub potential: f64,
    /// Dissipated power of the losses and the end stop (W, >= 0).
    pub power_diss: f64,
}

/// The transmission's forces of `plant`'s model (its own state is not used or changed) at
/// `state` under the motor torque `tau_theta` (N m, clipped to tau_theta_max) and the
/// external link torque `tau_ext` (N m), sigma held at `state->sigma`. The plant must use
/// the reduced model (`VST_ERR_INVALID_ARGUMENT` otherwise: the full model couples the
/// motor and link accelerations). `out->struct_size` must be set. No allocation.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_transmission(
    plant: *const VstPlant,
    state: *const VstState,
    tau_theta: f64,
    tau_ext: f64,
    out: *mut VstTransmission,
) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get(plant)?.model();
        let s: State = deref(state, "state")?.into();
        let o = deref_mut(out, "out")?;
        check_size::<VstTransmission>(o.struct_size, "VstTransmission")?;
        if p.model() != ModelKind::Reduced {
            return Err(fail!(
                VstStatus::VST_ERR_INVALID_ARGUMENT,
                "vst_plant_transmission needs a plant of the reduced model (VST_MODEL_REDUCED)"
            ));
        }
        for (n, v) in ["theta", "q", "sigma", "dtheta", "dq"]
            .iter()
            .zip(s.to_array())
        {
            finite(n, v)?;
        }
        let inputs = Inputs {
            tau_theta,
            sigma_d: s.sigma,
            tau_ext,
        };
        let tr = p.transmission(&s, &inputs)?;
        let pot = p.energy(&s).potential;
        *o = VstTransmission {
            struct_size: o.struct_size,
            f_theta: finite("f_theta", tr.f_theta)?,
            f_q: finite("f_q", tr.f_q)?,
            tau_m: tr.tau_m,
            j_theta: p.joint().inertias().j_theta,
            potential: finite("potential", pot)?,
            power_diss: tr.power_diss,
        };
        Ok(())
    })
}
