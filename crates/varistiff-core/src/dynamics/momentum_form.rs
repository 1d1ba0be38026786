//! The full model (4) of one transmission in momentum form, for a simulator that
//! integrates the link side itself and cannot take an acceleration coupling (the MuJoCo
//! actuator plugin: its actuator state's rate is evaluated before the link acceleration).
//!
//! From the kinetic energy (3), T = 1/2 [J_theta dtheta^2 + J_phi(phi) dphi^2] + the link's,
//! the motor's conjugate momentum is
//!
//!   p_theta = dT/d(dtheta) = J_theta dtheta + J_phi dphi = (J_theta + J_phi) dtheta - J_phi dq,
//!
//! and Euler-Lagrange for theta (dT/dtheta = 1/2 J_phi' dphi^2, since T depends on phi) gives
//!
//!   dp_theta/dt = f_theta + c,   c = 1/2 J_phi'(phi) dphi^2,
//!
//! with f_theta = tau_m - F_theta - tau_defl: no link acceleration appears. The link
//! equation with theta's acceleration eliminated (docs/dynamics.md, "Full model (4), per
//! joint") is
//!
//!   (M + a) ddq + h = f_q + c + J_phi (f_theta - c) / (J_theta + J_phi),
//!   a = J_phi J_theta / (J_theta + J_phi),
//!
//! so the simulator adds the armature a to the link and this link force. State (theta, q,
//! sigma, p_theta, dq) replaces (theta, q, sigma, dtheta, dq); dtheta follows from p_theta.

use super::plant::Plant;
use super::state::{Inputs, State};
use super::ModelKind;
use crate::error::Result;

/// The terms of [`Plant::momentum_form`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MomentumForm {
    /// Motor velocity dtheta = (p_theta + J_phi dq) / (J_theta + J_phi) (rad/s).
    pub dtheta: f64,
    /// Rate of the motor's momentum, dp_theta/dt = f_theta + c (N m).
    pub dp_theta: f64,
    /// Force on the link, f_q + c + J_phi (f_theta - c) / (J_theta + J_phi) (N m), next to
    /// the armature [`Self::armature`].
    pub link_force: f64,
    /// Armature a = J_phi J_theta / (J_theta + J_phi) the link carries (kg m^2, >= 0).
    pub armature: f64,
    /// Deflection inertia J_phi(phi) (kg m^2).
    pub j_phi: f64,
    /// Applied (saturated) motor torque (N m).
    pub tau_m: f64,
    /// Dissipated power of the losses and the end stop (W, >= 0).
    pub power_diss: f64,
    /// Potential energy of [`Plant::energy`] at the state (J: spring, end stop, gravity).
    pub potential: f64,
}

impl Plant {
    /// Motor momentum p_theta = (J_theta + J_phi) dtheta - J_phi dq of `state` (N m s);
    /// J_theta dtheta for the reduced model.
    pub fn motor_momentum(&self, state: &State) -> f64 {
        let (jphi, _) = self.j_phi(&self.spring(state));
        let b = self.joint.inertias().j_theta;
        (b + jphi) * state.dtheta - jphi * state.dq
    }

    /// Motor velocity dtheta = (p_theta + J_phi dq) / (J_theta + J_phi) of the motor
    /// momentum `p_theta` (N m s) at `state` (its `dtheta` is not used; rad/s): the inverse
    /// of [`Self::motor_momentum`], [`MomentumForm::dtheta`] without the forces (one
    /// element evaluation; none for the reduced model, p_theta / J_theta).
    pub fn motor_velocity(&self, state: &State, p_theta: f64) -> f64 {
        let b = self.joint.inertias().j_theta;
        let jphi = match self.model() {
            ModelKind::Reduced => 0.0,
            ModelKind::Full => self.j_phi(&self.spring(state)).0,
        };
        (p_theta + jphi * state.dq) / (b + jphi)
    }

    /// The transmission's terms of the full model (4) in momentum form (module docs) at
    /// `state` (its `dtheta` is not used: the motor velocity follows from `p_theta`, N m s)
    /// under `inputs`, sigma held at `state.sigma`. For the reduced model J_phi = c = 0,
    /// so dtheta = p_theta / J_theta and the link force is f_q. One spring evaluation:
    /// J_phi and the forces share it (only the end stop's damping is evaluated again, at
    /// the motor velocity found). Errors: `NonFinite` for a non-finite input.
    pub fn momentum_form(
        &self,
        state: &State,
        p_theta: f64,
        inputs: &Inputs,
    ) -> Result<MomentumForm> {
        crate::error::finite("p_theta", p_theta)?;
        let b = self.joint.inertias().j_theta;
        let mut sp = self.spring(state);
        let (jphi, _) = self.j_phi(&sp);
        let total = b + jphi;
        let st = State {
            dtheta: (p_theta + jphi * state.dq) / total,
            ..*state
        };
        self.respring_stop(&st, &mut sp); // = self.spring(&st): the stop's damping at st's dphi
        let tr = self.transmission_with(&st, inputs, &sp)?;
        Ok(MomentumForm {
            dtheta: st.dtheta,
            dp_theta: tr.f_theta + tr.c,
            link_force: tr.f_q + tr.c + jphi * (tr.f_theta - tr.c) / total,
            armature: jphi * b / total,
            j_phi: jphi,
            tau_m: tr.tau_m,
            power_diss: tr.power_diss,
            potential: self.potential_with(&st, &sp),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::MomentumForm;
    use crate::catalog;
    use crate::dynamics::{Inputs, ModelKind, Plant, PlantParams, State};

    /// A one-link joint in momentum form: ddq from (J_q + a) ddq = link_force, and
    /// dp_theta/dt = (J_theta + J_phi) ddtheta - J_phi ddq + J_phi' dphi^2 (the time
    /// derivative of p_theta), both equal the plant's own derivative of (5); p_theta ->
    /// dtheta is the inverse of `motor_momentum`.
    #[test]
    fn momentum_form_is_the_full_models_derivative() {
        for name in catalog::JOINT_NAMES {
            let joint = catalog::by_name(name).unwrap().unwrap();
            // a heavy roller, so that c = 1/2 J_phi' dphi^2 is far above the tolerance
            let mut inr = *joint.inertias();
            inr.j_r *= 1e3;
            let joint = joint.with_inertias(inr).unwrap();
            let j_q = joint.inertias().j_q;
            let b = joint.inertias().j_theta;
            let plant = Plant::new(joint, PlantParams::new(ModelKind::Full)).unwrap();
            let sigma = plant.joint().element().sigma_range().1 * 0.6
                + plant.joint().element().sigma_range().0 * 0.4;
            let phi_max = plant.joint().element().phi_max(sigma);
            for phi in [0.3 * phi_max, -0.8 * phi_max] {
                let s = State {
                    theta: 0.2 + phi,
                    q: 0.2,
                    sigma,
                    dtheta: 3.0,
                    dq: -2.0,
                    dsigma: 0.0,
                };
                let inputs = Inputs {
                    tau_theta: 3.0,
                    sigma_d: sigma,
                    tau_ext: 0.5,
                };
                let p = plant.motor_momentum(&s);
                let m = plant.momentum_form(&s, p, &inputs).unwrap();
                assert!(
                    (m.dtheta - s.dtheta).abs() < 1e-14,
                    "{name}: dtheta round trip"
                );
                let d = plant.derivative(&s, &inputs).unwrap();
                let scale = 1.0 + d.ddq.abs() + d.ddtheta.abs();
                let ddq = m.link_force / (j_q + m.armature);
                assert!(
                    (ddq - d.ddq).abs() < 1e-12 * scale,
                    "{name}: ddq {ddq} {}",
                    d.ddq
                );
                // dp/dt = d/dt [(B + J_phi) dtheta - J_phi dq], J_phi' by central differences
                let h = 1e-5;
                let jp = |ph: f64| {
                    let x = State {
                        theta: s.q + ph,
                        ..s
                    };
                    plant.motor_momentum(&State {
                        dtheta: 1.0,
                        dq: 0.0,
                        ..x
                    }) - b
                };
                let djphi = (jp(phi + h) - jp(phi - h)) / (2.0 * h);
                let dphi = s.dtheta - s.dq;
                let want = (b + m.j_phi) * d.ddtheta - m.j_phi * d.ddq + djphi * dphi * dphi;
                let c = 0.5 * djphi * dphi * dphi;
                assert!(
                    (m.dp_theta - want).abs() < 1e-10 * scale,
                    "{name}: dp_theta {} {want} (c = {c})",
                    m.dp_theta
                );
                assert!(
                    name != "vs_joint" || c.abs() > 1e-6 * scale,
                    "{name}: c = {c}"
                );
                assert!(m.armature >= 0.0 && m.armature <= m.j_phi);
                assert!(name != "vs_joint" || m.armature > 0.0, "vs_joint couples");
            }
        }
    }

    /// One spring evaluation gives what the momentum form was before (J_phi from a spring
    /// evaluation at `state`, then `transmission` at the motor velocity found, and
    /// `energy` for the potential) bit for bit, with the end stop engaged and damped (its
    /// damping the one term that depends on the motor velocity) and within the limit;
    /// `motor_velocity` is its dtheta and inverts `motor_momentum`.
    #[test]
    fn momentum_form_with_one_spring_evaluation_is_the_two_evaluation_form() {
        for model in [ModelKind::Full, ModelKind::Reduced] {
            for name in catalog::JOINT_NAMES {
                let joint = catalog::by_name(name).unwrap().unwrap();
                let b = joint.inertias().j_theta;
                let plant = Plant::new(joint, PlantParams::new(model)).unwrap();
                assert!(plant.end_stop().damping > 0.0, "{name}: a damped stop");
                let (lo, hi) = plant.joint().element().sigma_range();
                let sigma = 0.3 * lo + 0.7 * hi;
                let phi_max = plant.joint().element().phi_max(sigma);
                // within the limit, and into the stop by 0.2 % and 2 % of it (both sides)
                for phi in [0.5 * phi_max, 1.002 * phi_max, -1.02 * phi_max] {
                    let s = State {
                        theta: -0.3 + phi,
                        q: -0.3,
                        sigma,
                        dtheta: 11.0, // not used: the motor velocity comes from p_theta
                        dq: 0.8,
                        dsigma: 0.0,
                    };
                    let inputs = Inputs {
                        tau_theta: -2.0,
                        sigma_d: sigma,
                        tau_ext: 0.3,
                    };
                    let p_theta = 1.5 * b;
                    let m = plant.momentum_form(&s, p_theta, &inputs).unwrap();
                    // the former form: two spring evaluations and the energy's
                    let (jphi, _) = plant.j_phi(&plant.spring(&s));
                    let st = State {
                        dtheta: (p_theta + jphi * s.dq) / (b + jphi),
                        ..s
                    };
                    assert!(plant.end_stop_engaged(&st) == (phi.abs() > phi_max));
                    let tr = plant.transmission(&st, &inputs).unwrap();
                    let total = b + jphi;
                    let want = MomentumForm {
                        dtheta: st.dtheta,
                        dp_theta: tr.f_theta + tr.c,
                        link_force: tr.f_q + tr.c + jphi * (tr.f_theta - tr.c) / total,
                        armature: jphi * b / total,
                        j_phi: jphi,
                        tau_m: tr.tau_m,
                        power_diss: tr.power_diss,
                        potential: plant.energy(&s).potential,
                    };
                    assert_eq!(m, want, "{name} {model:?} phi {phi}");
                    if phi.abs() > phi_max && model == ModelKind::Full {
                        // the stop's damping works at the motor velocity, not at s.dtheta
                        assert!(m.power_diss > 0.0, "{name}: a damped stop dissipates");
                    }
                    let v = plant.motor_velocity(&s, p_theta);
                    assert_eq!(v.to_bits(), m.dtheta.to_bits(), "{name}");
                    let back = plant.motor_momentum(&State { dtheta: v, ..s });
                    assert!((back - p_theta).abs() <= 1e-15 * p_theta.abs(), "{name}");
                }
            }
        }
    }

    /// The reduced model: p_theta = J_theta dtheta and the link force is f_q.
    #[test]
    fn reduced_model_momentum_form_is_the_reduced_model() {
        let joint = catalog::by_name("vs_joint").unwrap().unwrap();
        let b = joint.inertias().j_theta;
        let plant = Plant::new(joint, PlantParams::new(ModelKind::Reduced)).unwrap();
        let s = State {
            theta: 0.25,
            q: 0.2,
            sigma: 0.02,
            dtheta: 0.7,
            dq: -0.4,
            dsigma: 0.0,
        };
        let inputs = Inputs {
            tau_theta: 3.0,
            sigma_d: 0.02,
            tau_ext: 0.5,
        };
        let m = plant.momentum_form(&s, b * s.dtheta, &inputs).unwrap();
        let tr = plant.transmission(&s, &inputs).unwrap();
        assert_eq!(m.dtheta, s.dtheta);
        assert_eq!(
            (m.link_force, m.dp_theta, m.armature),
            (tr.f_q, tr.f_theta, 0.0)
        );
    }
}
