//! The plant: a validated joint model (full (4)/(5) or reduced (6)-(7)) with gravity,
//! dissipation, stiffness actuator and end stop, and its state derivative.
//!
//! Full model, derived from the Lagrangian (3) with phi = theta - q:
//!
//!   T = 1/2 [J_theta thetadot^2 + J_q qdot^2 + J_phi(phi) phidot^2 + J_sigma sigmadot^2],
//!   J_phi(phi) = alpha^2 J_c + J_r j_r(phi)^2   (J_rv = J_r j_r^2 of (4)),
//!   V = V_el(phi, sigma) + V_grav(q) (+ V_stop(phi)).
//!
//! Euler-Lagrange gives M(x) xddot + c(x, xdot) + dV/dx = u with
//!
//!   M = [[J_theta + J_phi, -J_phi, 0], [-J_phi, J_q + J_phi, 0], [0, 0, J_sigma]]   (4)
//!   c = 1/2 J_phi'(phi) phidot^2 [1, -1, 0],   J_phi' = 2 J_r j_r dj_r/dphi
//!   dV/dx = [tau, -tau + g(q), dV/dsigma],     tau = dV_el/dphi
//!   u = [tau_theta - F_theta - F_phi, tau_ext - F_q + F_phi, tau_sigma - F_sigma]
//!
//! (F_*: friction torques, F_phi the deflection friction/damping, see `dissipation`).
//! That is the paper's (4) with c_theta = -c_q = J_r j_r j_r' phidot^2. The reduced model
//! (6)-(7) drops J_c, J_r, J_sigma: J_theta thetaddot + tau = tau_theta,
//! J_q qddot + g(q) = tau + tau_ext, sigma an input.

use super::adjuster::Adjuster;
use super::dissipation::{Dissipation, FrictionTorques};
use super::end_stop::{EndStop, EndStopEval};
use super::gravity::Gravity;
use super::state::{Energy, Inputs, State, StateDerivative};
use crate::elastic::ElasticEval;
use crate::error::{finite, Result, VsaError};
use crate::joint::Joint;

/// Which equations of motion the plant integrates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ModelKind {
    /// Full nonlinear model (4) in the generic form (5).
    #[default]
    Full,
    /// Reduced model (6)-(7): no J_c, J_r, J_sigma; sigma is an input.
    Reduced,
}

/// Everything about a plant besides the joint. Build with `PlantParams::new(kind)` and
/// struct update syntax.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantParams {
    /// Full or reduced equations.
    pub model: ModelKind,
    /// Gravity load on the link.
    pub gravity: Gravity,
    /// Damping and friction (default none).
    pub dissipation: Dissipation,
    /// Stiffness actuator model.
    pub adjuster: Adjuster,
    /// End stop at the deflection limit; `None`: [`EndStop::default_for`] the joint.
    pub end_stop: Option<EndStop>,
}

impl PlantParams {
    /// Defaults: no gravity, no dissipation, [`Adjuster::default`], default end stop.
    pub fn new(model: ModelKind) -> Self {
        Self {
            model,
            gravity: Gravity::None,
            dissipation: Dissipation::default(),
            adjuster: Adjuster::default(),
            end_stop: None,
        }
    }
}

/// Elastic quantities at one state, including the end stop.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpringState {
    /// The element evaluated at the clamped deflection `clamp(phi, -phi_max, phi_max)`;
    /// beyond the limit its potential is extended linearly in phi with the slope
    /// tau(phi_max) (the blocked mechanism keeps its torque; the stop adds the rest), and
    /// `dv_dsigma` is then the sigma-derivative of the whole potential at fixed phi,
    /// extension and end-stop spring included (the limit phi_max(sigma) may move with sigma).
    /// `k_phi`, `dk_dphi` stay those of the element at the clamped deflection.
    pub element: ElasticEval,
    /// The end stop.
    pub stop: EndStopEval,
    /// Deflection limit phi_max(sigma) used (rad).
    pub phi_max: f64,
}

/// [`Dissipation::torques`] with every coefficient 0, without its Coulomb branches: the
/// same products `0 * v`, so a non-finite velocity still yields NaN torques and power.
#[inline(always)]
fn lossless_torques(state: &State, sigma_dynamic: bool) -> FrictionTorques {
    let dphi = state.dphi();
    let phi = 0.0 * dphi;
    let theta = 0.0 * state.dtheta;
    let q = 0.0 * state.dq;
    let sigma = if sigma_dynamic {
        0.0 * state.dsigma
    } else {
        0.0
    };
    FrictionTorques {
        phi,
        theta,
        q,
        sigma,
        power: phi * dphi + theta * state.dtheta + q * state.dq + sigma * state.dsigma,
    }
}

/// The per-joint terms of the equations of motion that do not involve the link inertia or
/// gravity ([`Plant::transmission`]), with the adjuster's rates and the powers.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TransmissionForces {
    /// Motor-side force tau_m - F_theta - tau_defl (N m), before the full model's c.
    pub f_theta: f64,
    /// Link-side force tau_ext - F_q + tau_defl (N m), without gravity and c.
    pub f_q: f64,
    /// Deflection inertia J_phi(phi) of (4) (kg m^2; 0 for the reduced model).
    pub j_phi: f64,
    /// Centrifugal term c = 1/2 J_phi'(phi) dphi^2 of (4) (N m; 0 for the reduced model).
    pub c: f64,
    /// dsigma/dt and d2sigma/dt2 of the adjuster.
    pub dsigma: f64,
    /// See `dsigma`.
    pub ddsigma: f64,
    /// Applied (saturated) motor torque (N m).
    pub tau_m: f64,
    /// Adjuster drive torque.
    pub tau_sigma: f64,
    /// Dissipated power (W).
    pub power_diss: f64,
    /// Input power of motor, external torque and adjuster (W).
    pub power_in: f64,
}

/// A validated plant (immutable model; the state lives in [`State`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    pub(super) joint: Joint,
    pub(super) params: PlantParams,
    pub(super) end_stop: EndStop,
    pub(super) alpha2_jc: f64,
    /// `params.dissipation.is_none()`, cached for the derivative's hot path.
    pub(super) lossless: bool,
    /// m g l of `params.gravity` (N m), None without a load: the derivative's g(q) as one
    /// product, the same bits as `Gravity::torque` (a match over the gravity enum there
    /// cost the closed-loop run 2 % of its instructions in register spills).
    pub(super) mgl: Option<f64>,
}

/// The transmission's inputs must be finite (`NonFinite` naming the first that is not).
#[inline(always)]
fn check_inputs(inputs: &Inputs) -> Result<()> {
    finite("tau_theta", inputs.tau_theta)?;
    finite("sigma_d", inputs.sigma_d)?;
    finite("tau_ext", inputs.tau_ext)?;
    Ok(())
}

impl Plant {
    /// Validates `params` against `joint`: gravity, dissipation, adjuster and end stop
    /// parameters; a PD-servo adjuster needs the full model and J_sigma > 0
    /// (`VsaError::Invalid` naming "adjuster" otherwise); M(x) must be positive definite
    /// in floating point (`VsaError::Invalid` naming "mass matrix"; see `docs/dynamics.md`).
    pub fn new(joint: Joint, params: PlantParams) -> Result<Self> {
        params.gravity.validate()?;
        params.dissipation.validate()?;
        params.adjuster.validate()?;
        let inr = *joint.inertias();
        inr.validate()?;
        if params.adjuster.is_dynamic() {
            if params.model == ModelKind::Reduced {
                return Err(VsaError::Invalid {
                    name: "adjuster",
                    value: 0.0,
                    valid: "a PD-servo adjuster needs the full model (the reduced model takes \
                            sigma as an input: use Ideal or Kinematic)",
                });
            }
            if inr.j_sigma <= 0.0 {
                return Err(VsaError::Invalid {
                    name: "J_sigma",
                    value: inr.j_sigma,
                    valid: "must be > 0 for a PD-servo adjuster (J_sigma = 0 means a \
                            kinematic sigma: use Ideal or Kinematic)",
                });
            }
        }
        let j_red = inr.j_theta * inr.j_q / (inr.j_theta + inr.j_q);
        let end_stop = match params.end_stop {
            Some(s) => {
                s.validate()?;
                s
            }
            None => EndStop::default_for(joint.element(), j_red),
        };
        let alpha = inr.alpha();
        let plant = Self {
            alpha2_jc: alpha * alpha * inr.j_c,
            lossless: params.dissipation.is_none(),
            mgl: match params.gravity {
                Gravity::None => None,
                g => Some(g.scale()),
            },
            joint,
            params,
            end_stop,
        };
        plant.check_mass_matrix()?;
        Ok(plant)
    }

    /// Full model with default parameters.
    pub fn full(joint: Joint) -> Result<Self> {
        Self::new(joint, PlantParams::new(ModelKind::Full))
    }

    /// Reduced model with default parameters.
    pub fn reduced(joint: Joint) -> Result<Self> {
        Self::new(joint, PlantParams::new(ModelKind::Reduced))
    }

    /// The joint.
    pub fn joint(&self) -> &Joint {
        &self.joint
    }
    /// The parameters (with `end_stop` as given, possibly `None`).
    pub fn params(&self) -> &PlantParams {
        &self.params
    }
    /// The end stop in use.
    pub fn end_stop(&self) -> &EndStop {
        &self.end_stop
    }
    /// Full or reduced.
    pub fn model(&self) -> ModelKind {
        self.params.model
    }
    /// The gravity model: g(q) and dg/dq for controllers.
    pub fn gravity(&self) -> &Gravity {
        &self.params.gravity
    }
    /// True when sigma is a dynamic degree of freedom (full model with a PD servo).
    pub fn sigma_is_dynamic(&self) -> bool {
        self.params.adjuster.is_dynamic()
    }

    /// Clamps an adjuster set-point to the element's sigma range.
    #[inline]
    pub fn clamp_sigma(&self, sigma: f64) -> f64 {
        let (lo, hi) = self.joint.element().sigma_range();
        sigma.clamp(lo, hi)
    }

    /// Spring quantities at `state`: the element at the clamped deflection and the end stop.
    #[inline]
    pub fn spring(&self, state: &State) -> SpringState {
        self.spring_inline(state)
    }

    /// The joint torque the spring applies to the link at `state` (N m): the element's
    /// torque, the end stop's (with its damping) and the deflection damping, as
    /// [`Self::transmission`] applies them (its tau_defl), what an ideal joint-torque
    /// sensor between spring and link reads.
    pub fn joint_torque(&self, state: &State) -> f64 {
        let sp = self.spring_inline(state);
        let fr = self.friction_inline(state);
        sp.element.tau + sp.stop.tau + fr.phi
    }

    /// The dissipation torques at `state` (the lossless plant's exact zeros otherwise),
    /// always inlined as [`Self::spring_inline`] is.
    #[inline(always)]
    fn friction_inline(&self, state: &State) -> FrictionTorques {
        if self.lossless {
            lossless_torques(state, self.sigma_is_dynamic())
        } else {
            self.params.dissipation.torques(
                state.dtheta,
                state.dq,
                state.dsigma,
                self.sigma_is_dynamic(),
            )
        }
    }

    /// [`Self::spring`], always inlined (the derivative's hot path: the result stays in
    /// registers instead of being returned through memory).
    #[inline(always)]
    fn spring_inline(&self, state: &State) -> SpringState {
        let el = self.joint.element();
        let phi = state.phi();
        let phi_max = el.phi_max(state.sigma);
        let phi_c = phi.clamp(-phi_max, phi_max);
        let mut element = el.eval(phi_c, state.sigma);
        let stop = self.end_stop.eval(phi, state.dphi(), phi_max);
        if stop.engaged {
            // C1 extension of V_el beyond the limit: the blocked mechanism keeps tau(phi_max).
            let ext = phi - phi_c;
            element.potential += element.tau * ext;
            // dV/dsigma of V_el(phi_c) + tau(phi_c) ext + k_s p^2 / 2 with phi_c = s m(sigma),
            // p = |phi| - m(sigma): dV_el/dsigma + dtau/dsigma ext + m' p (k_phi(phi_c) - k_s)
            // (the last term is 0 unless the limit moves with sigma, as for the two-motor
            // elements, m = limit - |sigma|).
            let dm = el.dphi_max_dsigma(state.sigma);
            let p = phi.abs() - phi_max;
            element.dv_dsigma +=
                element.dtau_dsigma * ext + dm * p * (element.k_phi - self.end_stop.stiffness);
        }
        SpringState {
            element,
            stop,
            phi_max,
        }
    }

    /// True when the end stop is engaged at `state`, `|phi| > phi_max(sigma)`: the same
    /// test as `self.spring(state).stop.engaged`, without evaluating the element.
    #[inline]
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn end_stop_engaged(&self, state: &State) -> bool {
        // EndStop::eval: engaged unless p <= 0 (so also for a NaN penetration)
        !(self.end_stop_penetration(state) <= 0.0)
    }

    /// Penetration |phi| - phi_max(sigma) of the end stop (rad; > 0 engaged): the event
    /// function of a contact.
    #[inline]
    pub fn end_stop_penetration(&self, state: &State) -> f64 {
        state.phi().abs() - self.joint.element().phi_max(state.sigma)
    }

    /// Variable deflection inertia J_phi(phi) = alpha^2 J_c + J_r j_r^2 (kg m^2) and its
    /// phi-derivative, from a spring evaluation; both 0 for the reduced model.
    #[inline]
    pub(crate) fn j_phi(&self, sp: &SpringState) -> (f64, f64) {
        if self.params.model == ModelKind::Reduced {
            return (0.0, 0.0);
        }
        let jr_in = self.joint.inertias().j_r;
        let jr = sp.element.j_r;
        let d = if sp.stop.engaged {
            0.0
        } else {
            2.0 * jr_in * jr * sp.element.dj_r_dphi
        };
        (self.alpha2_jc + jr_in * jr * jr, d)
    }

    /// Kinetic and potential energy of `state` (J). The kinetic energy counts J_sigma only
    /// when sigma is dynamic.
    pub fn energy(&self, state: &State) -> Energy {
        self.energy_with(state, &self.spring(state))
    }

    /// [`Self::energy`] from the spring evaluation `sp = self.spring(state)` already at
    /// hand (the simulator's log reuses one evaluation for several signals).
    pub(crate) fn energy_with(&self, state: &State, sp: &SpringState) -> Energy {
        let inr = self.joint.inertias();
        let (jphi, _) = self.j_phi(sp);
        let dphi = state.dphi();
        let mut kin = inr.j_theta * state.dtheta * state.dtheta
            + inr.j_q * state.dq * state.dq
            + jphi * dphi * dphi;
        if self.sigma_is_dynamic() {
            kin += inr.j_sigma * state.dsigma * state.dsigma;
        }
        Energy {
            kinetic: 0.5 * kin,
            potential: self.potential_with(state, sp),
        }
    }

    /// The potential energy of [`Self::energy`] (J: spring, end stop and gravity) from the
    /// spring evaluation `sp = self.spring(state)` at hand (it does not depend on the rates,
    /// so the end stop's `sp.stop` may be evaluated at any dphi).
    #[inline(always)]
    pub(crate) fn potential_with(&self, state: &State, sp: &SpringState) -> f64 {
        sp.element.potential + sp.stop.potential + self.params.gravity.potential(state.q)
    }

    /// The end stop re-evaluated in `sp` at `state`'s rate dphi, the only part of a spring
    /// evaluation that depends on a rate (its damping): `sp` of another state with the
    /// same theta, q and sigma becomes `self.spring(state)` bit for bit, without
    /// evaluating the element again.
    #[inline(always)]
    pub(crate) fn respring_stop(&self, state: &State, sp: &mut SpringState) {
        if sp.stop.engaged {
            sp.stop = self.end_stop.eval(state.phi(), state.dphi(), sp.phi_max);
        }
    }

    /// Applies a new set-point at a control instant, before integrating the next period.
    /// Ideal adjuster: sigma jumps to the clamped set-point, dsigma = 0. Kinematic: dsigma is
    /// set to the law's rate. Returns the work the jump injected (J; the potential change
    /// of an ideal jump, else 0).
    pub fn apply_setpoint(&self, state: &mut State, sigma_d: f64) -> f64 {
        let sd = self.clamp_sigma(sigma_d);
        match self.params.adjuster {
            Adjuster::Ideal => {
                let before = self.energy(state).potential;
                state.sigma = sd;
                state.dsigma = 0.0;
                self.energy(state).potential - before
            }
            Adjuster::Kinematic { .. } => {
                state.dsigma = self.params.adjuster.kinematic_rate(sd - state.sigma).0;
                0.0
            }
            Adjuster::PdServo { .. } => 0.0,
        }
    }

    /// The transmission's part of the equations of motion at `state` under `inputs`:
    /// everything of (4) / (6)-(7) but the link inertia and gravity. The single joint
    /// ([`Self::derivative`]) and the robot (`crate::robot`) share it, so that a one-link
    /// robot is the single joint to rounding; the C ABI's `vst_plant_transmission` gives it
    /// to simulators that integrate the link side themselves (the MuJoCo plugin).
    /// Errors: `NonFinite` for a non-finite input.
    #[inline(always)]
    pub fn transmission(&self, state: &State, inputs: &Inputs) -> Result<TransmissionForces> {
        Ok(self.transmission_and_spring(state, inputs)?.0)
    }

    /// [`Self::transmission`] and the spring evaluation it used (`self.spring(state)` bit
    /// for bit), for the callers that also report the spring or its potential.
    #[inline(always)]
    fn transmission_and_spring(
        &self,
        state: &State,
        inputs: &Inputs,
    ) -> Result<(TransmissionForces, SpringState)> {
        check_inputs(inputs)?;
        let sp = self.spring_inline(state);
        Ok((self.forces(state, inputs, &sp), sp))
    }

    /// [`Self::transmission`] and the potential of [`Self::energy`] (J) at `state` from one
    /// spring evaluation (the C ABI's `vst_plant_transmission`, which reports both).
    pub fn transmission_and_potential(
        &self,
        state: &State,
        inputs: &Inputs,
    ) -> Result<(TransmissionForces, f64)> {
        let (tr, sp) = self.transmission_and_spring(state, inputs)?;
        Ok((tr, self.potential_with(state, &sp)))
    }

    /// [`Self::transmission`] from the spring evaluation `sp = self.spring(state)` at hand
    /// (the momentum form evaluates the spring once for J_phi and the forces).
    #[inline(always)]
    pub(crate) fn transmission_with(
        &self,
        state: &State,
        inputs: &Inputs,
        sp: &SpringState,
    ) -> Result<TransmissionForces> {
        check_inputs(inputs)?;
        Ok(self.forces(state, inputs, sp))
    }

    /// The transmission's forces at `state` from the spring evaluation `sp` at `state`,
    /// `inputs` checked finite by the caller.
    #[inline(always)]
    fn forces(&self, state: &State, inputs: &Inputs, sp: &SpringState) -> TransmissionForces {
        let inr = self.joint.inertias();
        let fr = self.friction_inline(state);
        let tmax = self.joint.tau_theta_max();
        let tau_m = inputs.tau_theta.clamp(-tmax, tmax);
        let tau_defl = sp.element.tau + sp.stop.tau + fr.phi;
        let f_theta = tau_m - fr.theta - tau_defl;
        let f_q = inputs.tau_ext - fr.q + tau_defl;
        let (jphi, c) = match self.params.model {
            ModelKind::Reduced => (0.0, 0.0),
            ModelKind::Full => {
                let (jphi, djphi) = self.j_phi(sp);
                let dphi = state.dphi();
                (jphi, 0.5 * djphi * dphi * dphi)
            }
        };

        let sd = self.clamp_sigma(inputs.sigma_d);
        let e = sd - state.sigma;
        let dvs = sp.element.dv_dsigma;
        let adj = &self.params.adjuster;
        let (dsigma, ddsigma, tau_sigma) = match adj {
            Adjuster::Ideal => (0.0, 0.0, dvs),
            Adjuster::Kinematic { .. } => {
                let (rate, slope) = adj.kinematic_rate(e);
                (rate, -slope * rate, dvs)
            }
            Adjuster::PdServo { .. } => {
                let ts = adj.servo_torque(e, state.dsigma, dvs);
                (state.dsigma, (ts - dvs - fr.sigma) / inr.j_sigma, ts)
            }
        };
        TransmissionForces {
            f_theta,
            f_q,
            j_phi: jphi,
            c,
            dsigma,
            ddsigma,
            tau_m,
            tau_sigma,
            power_diss: fr.power + sp.stop.power,
            power_in: tau_m * state.dtheta + inputs.tau_ext * state.dq + tau_sigma * dsigma,
        }
    }

    /// State derivative of the plant at `state` under `inputs` (held constant), the
    /// right-hand side that the simulator integrates and that an external ODE solver can
    /// be compared against. Full model: solves (5) with M, c, dV/dx of the module docs;
    /// reduced model: (6)-(7) with g(q) on the left. Errors: `NonFinite` for a non-finite
    /// input or a non-finite result (e.g. a deflection outside the element's domain).
    #[inline]
    pub fn derivative(&self, state: &State, inputs: &Inputs) -> Result<StateDerivative> {
        let tr = self.transmission(state, inputs)?;
        self.derivative_from(state, &tr)
    }

    /// [`Self::derivative`] and the spring evaluation it used, `self.spring(state)` bit for
    /// bit: the simulator's control tick logs both (one spring evaluation, not two).
    #[inline]
    pub(crate) fn derivative_and_spring(
        &self,
        state: &State,
        inputs: &Inputs,
    ) -> Result<(StateDerivative, SpringState)> {
        let (tr, sp) = self.transmission_and_spring(state, inputs)?;
        Ok((self.derivative_from(state, &tr)?, sp))
    }

    /// The state derivative from the transmission's forces `tr` at `state`.
    #[inline(always)]
    fn derivative_from(&self, state: &State, tr: &TransmissionForces) -> Result<StateDerivative> {
        let inr = self.joint.inertias();
        let mut f_theta = tr.f_theta;
        let g_q = match self.mgl {
            None => 0.0 * state.q,
            Some(mgl) => mgl * state.q.sin(),
        };
        let mut f_q = tr.f_q - g_q;
        let (ddtheta, ddq) = match self.params.model {
            ModelKind::Reduced => (f_theta / inr.j_theta, f_q / inr.j_q),
            ModelKind::Full => {
                let jphi = tr.j_phi;
                f_theta -= tr.c;
                f_q += tr.c;
                let (m11, m22) = (inr.j_theta + jphi, inr.j_q + jphi);
                let det = inr.j_theta * inr.j_q + jphi * (inr.j_theta + inr.j_q);
                (
                    (m22 * f_theta + jphi * f_q) / det,
                    (jphi * f_theta + m11 * f_q) / det,
                )
            }
        };
        let (dsigma, ddsigma, tau_m, tau_sigma) = (tr.dsigma, tr.ddsigma, tr.tau_m, tr.tau_sigma);
        let out = StateDerivative {
            dtheta: state.dtheta,
            dq: state.dq,
            dsigma,
            ddtheta,
            ddq,
            ddsigma,
            tau_m,
            tau_sigma,
            power_diss: tr.power_diss,
            power_in: tr.power_in,
        };
        finite("ddtheta", out.ddtheta)?;
        finite("ddq", out.ddq)?;
        finite("ddsigma", out.ddsigma)?;
        finite("power_in", out.power_in)?;
        finite("power_diss", out.power_diss)?;
        Ok(out)
    }
}
