//! The generalised-momentum observer on the link side, discrete at the control rate.
//!
//! Continuous form (De Luca et al. 2006), with p = M(q) dq:
//!
//!   r = K_O (p(t) - p(0) - integral_0^t (tau_J + C(q, dq)' dq - g(q) + r) ds).
//!
//! The link equation M ddq + C dq + g = tau_J + tau_ext and dM/dt = C + C' give
//! dp/dt = tau_J + C' dq - g + tau_ext, hence dr/dt = K_O (tau_ext - r): on the exact model
//! r is tau_ext through a first-order lag of gain K_O, joint by joint.
//!
//! tau_J is the spring torque from the measured deflection phi = theta - q and adjuster
//! sigma through the nominal element (and end stop): no torque sensor (paper, Sec. V.B).
//! Where a joint torque is measured, [`MomentumObserver::step_with_torque`] takes it as
//! tau_J instead; the rest of the update is shared.
//! Friction, the full model's deflection inertia and noise are model error and show in r.
//!
//! Discretisation (stated, because r is logged and thresholded): with the samples k at the
//! control instants t_k, b_k = tau_J + C' dq - g at the measured state, the integral by the
//! trapezoid rule with r taken implicitly (Tustin's rule for the lag, stable for any K_O T):
//!
//!   I_k = I_{k-1} + T/2 (b_{k-1} + b_k + r_{k-1} + r_k),   r_k = K_O (p_k - p_0 - I_k),
//!
//! solved for r_k in closed form: r_k = K_O (p_k - p_0 - I_{k-1} - T/2 (b_{k-1} + b_k +
//! r_{k-1})) / (1 + K_O T/2). T = t_k - t_{k-1} from the measurement times.

use crate::error::{finite, positive, Result, VsaError};
use crate::rigid::{gravity_torque, momentum_and_coriolis_transpose, RigidBodyData};
use crate::robot::{Robot, RobotMeasurement};

/// The momentum observer of a [`Robot`] (a joint is the one-link robot). Allocation-free
/// in [`Self::step`]; its state is reset by [`Self::reset`].
#[derive(Clone, Debug)]
pub struct MomentumObserver {
    robot: Robot,
    rigid: RigidBodyData,
    gain: Vec<f64>,
    p0: Vec<f64>,
    integral: Vec<f64>,
    r: Vec<f64>,
    b_prev: Vec<f64>,
    p: Vec<f64>,
    ct_dq: Vec<f64>,
    g: Vec<f64>,
    tau_j: Vec<f64>,
    t_prev: f64,
    started: bool,
}

impl MomentumObserver {
    /// `gain`: K_O per joint (1/s, > 0 and finite), n long.
    pub fn new(robot: &Robot, gain: &[f64]) -> Result<Self> {
        let n = robot.n();
        if gain.len() != n {
            return Err(VsaError::Invalid {
                name: "observer gain",
                value: gain.len() as f64,
                valid: "one gain K_O (1/s) per joint",
            });
        }
        for &k in gain {
            positive("observer gain", k)?;
        }
        let z = || vec![0.0; n];
        Ok(Self {
            rigid: RigidBodyData::new(robot.rigid()),
            robot: robot.clone(),
            gain: gain.to_vec(),
            p0: z(),
            integral: z(),
            r: z(),
            b_prev: z(),
            p: z(),
            ct_dq: z(),
            g: z(),
            tau_j: z(),
            t_prev: 0.0,
            started: false,
        })
    }

    /// Number of joints.
    pub fn n(&self) -> usize {
        self.gain.len()
    }
    /// K_O per joint (1/s).
    pub fn gain(&self) -> &[f64] {
        &self.gain
    }
    /// The residual r after the last step (N m), zero before the first.
    pub fn residual(&self) -> &[f64] {
        &self.r
    }
    /// The spring torque tau_J used at the last step (N m).
    pub fn spring_torque(&self) -> &[f64] {
        &self.tau_j
    }
    /// g(q) at the last measured q (N m).
    pub fn gravity(&self) -> &[f64] {
        &self.g
    }

    /// Forgets the run: the next step is the new t = 0 (p(0) and r = 0 there).
    pub fn reset(&mut self) {
        self.started = false;
        self.r.fill(0.0);
        self.integral.fill(0.0);
    }

    /// One observer update from the measurement at `meas.t`, tau_J from the measured
    /// deflection and adjuster through the nominal element and end stop; returns the
    /// residual. Errors: a non-finite measurement or result, a time not after the previous
    /// one.
    pub fn step(&mut self, meas: &RobotMeasurement<'_>) -> Result<&[f64]> {
        self.rigid_terms(meas)?;
        for (i, plant) in self.robot.transmissions().iter().enumerate() {
            let sp = plant.spring(&measured_state(meas, i)?);
            self.tau_j[i] = sp.element.tau + sp.stop.tau;
        }
        self.integrate(meas.t)
    }

    /// [`Self::step`] with tau_J measured: `tau_measured` is the joint torque per joint
    /// (N m, finite, n long), e.g. a joint-torque sensor's, used instead of the element's
    /// torque at the measured deflection; the rest of the update is the same. Fed the
    /// element's torque at the measured state it equals [`Self::step`] bit for bit.
    /// Errors: a wrong length or a non-finite torque (typed, naming the parameter), and
    /// those of [`Self::step`].
    pub fn step_with_torque(
        &mut self,
        meas: &RobotMeasurement<'_>,
        tau_measured: &[f64],
    ) -> Result<&[f64]> {
        if tau_measured.len() != self.n() {
            return Err(VsaError::Invalid {
                name: "measured joint torque",
                value: tau_measured.len() as f64,
                valid: "one joint torque (N m) per joint",
            });
        }
        self.rigid_terms(meas)?;
        for (i, (tau_j, &tau)) in self.tau_j.iter_mut().zip(tau_measured).enumerate() {
            measured_state(meas, i)?;
            *tau_j = finite("measured joint torque", tau)?;
        }
        self.integrate(meas.t)
    }

    /// p = M(q) dq, C(q, dq)' dq and g(q) at the measured state.
    fn rigid_terms(&mut self, meas: &RobotMeasurement<'_>) -> Result<()> {
        let rigid = self.robot.rigid();
        momentum_and_coriolis_transpose(
            rigid,
            &mut self.rigid,
            meas.q,
            meas.dq,
            &mut self.p,
            &mut self.ct_dq,
        )?;
        gravity_torque(rigid, &mut self.rigid, meas.q, &mut self.g)
    }

    /// The discrete update of the module docs at time `t` from p, C' dq, g and tau_J.
    fn integrate(&mut self, t: f64) -> Result<&[f64]> {
        let n = self.n();
        if !self.started {
            self.started = true;
            self.t_prev = t;
            for i in 0..n {
                self.p0[i] = self.p[i];
                self.integral[i] = 0.0;
                self.r[i] = 0.0;
                self.b_prev[i] = self.tau_j[i] + self.ct_dq[i] - self.g[i];
            }
            return Ok(&self.r);
        }
        let dt = t - self.t_prev;
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(VsaError::Invalid {
                name: "observer time step",
                value: dt,
                valid: "measurement times must increase",
            });
        }
        self.t_prev = t;
        let h = 0.5 * dt;
        for i in 0..n {
            let k = self.gain[i];
            let b = self.tau_j[i] + self.ct_dq[i] - self.g[i];
            let known = self.integral[i] + h * (self.b_prev[i] + b + self.r[i]);
            let r = k * (self.p[i] - self.p0[i] - known) / (1.0 + k * h);
            self.integral[i] = known + h * r;
            self.r[i] = finite("observer residual", r)?;
            self.b_prev[i] = b;
        }
        Ok(&self.r)
    }
}

/// Joint `i`'s measured state, every channel checked finite (dsigma: 0, not measured).
fn measured_state(meas: &RobotMeasurement<'_>, i: usize) -> Result<crate::dynamics::State> {
    Ok(crate::dynamics::State {
        theta: finite("theta", meas.theta[i])?,
        q: finite("q", meas.q[i])?,
        sigma: finite("sigma", meas.sigma[i])?,
        dtheta: finite("dtheta", meas.dtheta[i])?,
        dq: finite("dq", meas.dq[i])?,
        dsigma: 0.0,
    })
}
