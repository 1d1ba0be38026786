//! The transmission's forces at a given state, for simulators that integrate the link side
//! themselves (the MuJoCo actuator plugin): the core's `Plant::transmission`, the same
//! terms the single joint and the robot integrate, with the plant's losses and end stop.

use crate::error::{fail, guard, VstStatus};
use crate::handle::{self, all_finite, check_size, deref, deref_mut, finite};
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
        all_finite(
            ["theta", "q", "sigma", "dtheta", "dq"],
            [s.theta, s.q, s.sigma, s.dtheta, s.dq],
        )?;
        let inputs = Inputs {
            tau_theta,
            sigma_d: s.sigma,
            tau_ext,
        };
        // one spring evaluation for the forces and the potential
        let (tr, pot) = p.transmission_and_potential(&s, &inputs)?;
        all_finite(["f_theta", "f_q", "potential"], [tr.f_theta, tr.f_q, pot])?;
        *o = VstTransmission {
            struct_size: o.struct_size,
            f_theta: tr.f_theta,
            f_q: tr.f_q,
            tau_m: tr.tau_m,
            j_theta: p.joint().inertias().j_theta,
            potential: pot,
            power_diss: tr.power_diss,
        };
        Ok(())
    })
}

/// The full model (4) of one transmission in momentum form ([`vst_plant_momentum_form`]):
/// for a simulator whose motor-side rates are evaluated before the link acceleration (the
/// MuJoCo plugin). The motor's state is its momentum p_theta = (J_theta + J_phi) dtheta -
/// J_phi dq, with dp_theta/dt = `dp_theta`; the link carries the armature `armature` and
/// the force `link_force` (docs/mujoco.md, "The full model").
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VstMomentumForm {
    /// Must be `sizeof(VstMomentumForm)`.
    pub struct_size: usize,
    /// Motor velocity dtheta = (p_theta + J_phi dq) / (J_theta + J_phi) (rad/s).
    pub dtheta: f64,
    /// dp_theta/dt = f_theta + c, c = 1/2 J_phi'(phi) dphi^2 (N m).
    pub dp_theta: f64,
    /// Force on the link f_q + c + J_phi (f_theta - c) / (J_theta + J_phi) (N m).
    pub link_force: f64,
    /// Armature a = J_phi J_theta / (J_theta + J_phi) of the link (kg m^2, >= 0).
    pub armature: f64,
    /// Deflection inertia J_phi(phi) (kg m^2).
    pub j_phi: f64,
    /// The applied (saturated) motor torque tau_m (N m).
    pub tau_m: f64,
    /// Spring (and end-stop) potential V(phi, sigma) (J).
    pub potential: f64,
    /// Dissipated power of the losses and the end stop (W, >= 0).
    pub power_diss: f64,
}

/// The transmission of `plant` (either model; the reduced model has J_phi = 0) in
/// momentum form at `state` (its `dtheta` is not used) with motor momentum `p_theta`
/// (N m s) under the motor torque `tau_theta` (N m, clipped to tau_theta_max) and the
/// external link torque `tau_ext` (N m), sigma held at `state->sigma`.
/// `out->struct_size` must be set. No allocation.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_momentum_form(
    plant: *const VstPlant,
    state: *const VstState,
    p_theta: f64,
    tau_theta: f64,
    tau_ext: f64,
    out: *mut VstMomentumForm,
) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get(plant)?.model();
        let s: State = deref(state, "state")?.into();
        let o = deref_mut(out, "out")?;
        check_size::<VstMomentumForm>(o.struct_size, "VstMomentumForm")?;
        all_finite(["theta", "q", "sigma", "dq"], [s.theta, s.q, s.sigma, s.dq])?;
        let inputs = Inputs {
            tau_theta,
            sigma_d: s.sigma,
            tau_ext,
        };
        let m = p.momentum_form(&s, p_theta, &inputs)?;
        all_finite(
            ["dtheta", "dp_theta", "link_force", "potential"],
            [m.dtheta, m.dp_theta, m.link_force, m.potential],
        )?;
        *o = VstMomentumForm {
            struct_size: o.struct_size,
            dtheta: m.dtheta,
            dp_theta: m.dp_theta,
            link_force: m.link_force,
            armature: m.armature,
            j_phi: m.j_phi,
            tau_m: m.tau_m,
            potential: m.potential,
            power_diss: m.power_diss,
        };
        Ok(())
    })
}

/// The motor momentum p_theta = (J_theta + J_phi) dtheta - J_phi dq of `plant` at `state`
/// (N m s; J_theta dtheta for the reduced model) into `out`: the actuator state of a
/// start with the motor moving.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_motor_momentum(
    plant: *const VstPlant,
    state: *const VstState,
    out: *mut f64,
) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get(plant)?.model();
        let s: State = deref(state, "state")?.into();
        let o = deref_mut(out, "out")?;
        for (n, v) in ["theta", "q", "sigma", "dtheta", "dq"]
            .iter()
            .zip(s.to_array())
        {
            finite(n, v)?;
        }
        *o = finite("p_theta", p.motor_momentum(&s))?;
        Ok(())
    })
}

/// The motor velocity dtheta = (p_theta + J_phi dq) / (J_theta + J_phi) of `plant` at
/// `state` (its `dtheta` is not used) with motor momentum `p_theta` (N m s) into `out`
/// (rad/s): the inverse of [`vst_plant_motor_momentum`], the `dtheta` of
/// [`vst_plant_momentum_form`] without its forces (for a controller's measurement; one
/// element evaluation, none for the reduced model: p_theta / J_theta). No allocation.
#[no_mangle]
pub unsafe extern "C" fn vst_plant_motor_velocity(
    plant: *const VstPlant,
    state: *const VstState,
    p_theta: f64,
    out: *mut f64,
) -> VstStatus {
    guard(|| unsafe {
        let p = handle::get(plant)?.model();
        let s: State = deref(state, "state")?.into();
        let o = deref_mut(out, "out")?;
        for (n, v) in ["theta", "q", "sigma", "dq", "p_theta"]
            .iter()
            .zip([s.theta, s.q, s.sigma, s.dq, p_theta])
        {
            finite(n, v)?;
        }
        *o = finite("dtheta", p.motor_velocity(&s, p_theta))?;
        Ok(())
    })
}
