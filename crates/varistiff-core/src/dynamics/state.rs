//! Plant state, inputs and state derivative (plain data, separate from the model).

/// State of a joint: configuration x = (theta, q, sigma) of (5) and its velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    /// Motor angle theta, link side of the gear (rad).
    pub theta: f64,
    /// Link angle q (rad).
    pub q: f64,
    /// Stiffness adjuster position sigma (element's sigma unit).
    pub sigma: f64,
    /// dtheta/dt (rad/s).
    pub dtheta: f64,
    /// dq/dt (rad/s).
    pub dq: f64,
    /// dsigma/dt (sigma unit/s).
    pub dsigma: f64,
}

impl State {
    /// A state at rest at `(theta, q, sigma)`.
    pub fn at_rest(theta: f64, q: f64, sigma: f64) -> Self {
        Self {
            theta,
            q,
            sigma,
            ..Self::default()
        }
    }
    /// Deflection phi = theta - q (rad).
    #[inline]
    pub fn phi(&self) -> f64 {
        self.theta - self.q
    }
    /// Deflection rate dphi/dt (rad/s).
    #[inline]
    pub fn dphi(&self) -> f64 {
        self.dtheta - self.dq
    }
    /// The six fields as an array `[theta, q, sigma, dtheta, dq, dsigma]`.
    #[inline]
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.theta,
            self.q,
            self.sigma,
            self.dtheta,
            self.dq,
            self.dsigma,
        ]
    }
    /// Inverse of [`Self::to_array`].
    #[inline]
    pub fn from_array(a: &[f64; 6]) -> Self {
        Self {
            theta: a[0],
            q: a[1],
            sigma: a[2],
            dtheta: a[3],
            dq: a[4],
            dsigma: a[5],
        }
    }
    /// True when every field is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }
}

/// Inputs of the plant over an integration step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inputs {
    /// Commanded motor torque tau_theta (N m); the plant saturates it at
    /// +-[`crate::Joint::tau_theta_max`].
    pub tau_theta: f64,
    /// Adjuster set-point sigma_d (sigma unit); clamped to the element's sigma range.
    pub sigma_d: f64,
    /// External torque on the link tau_ext (N m).
    pub tau_ext: f64,
}

/// Time derivative of the state, with the torques and powers it implies.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StateDerivative {
    /// dtheta/dt (rad/s).
    pub dtheta: f64,
    /// dq/dt (rad/s).
    pub dq: f64,
    /// dsigma/dt (sigma unit/s).
    pub dsigma: f64,
    /// d2theta/dt2 (rad/s^2).
    pub ddtheta: f64,
    /// d2q/dt2 (rad/s^2).
    pub ddq: f64,
    /// d2sigma/dt2 (sigma unit/s^2).
    pub ddsigma: f64,
    /// Motor torque actually applied (after saturation) (N m).
    pub tau_m: f64,
    /// Adjuster drive torque/force tau_sigma (servo output, or dV/dsigma for the ideal and
    /// kinematic adjusters).
    pub tau_sigma: f64,
    /// Total dissipated power (W, >= 0).
    pub power_diss: f64,
    /// Total input power tau_m dtheta + tau_ext dq + tau_sigma dsigma (W).
    pub power_in: f64,
}

impl StateDerivative {
    /// `[dtheta, dq, dsigma, ddtheta, ddq, ddsigma]`: the derivative of [`State::to_array`].
    #[inline]
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.dtheta,
            self.dq,
            self.dsigma,
            self.ddtheta,
            self.ddq,
            self.ddsigma,
        ]
    }
}

/// Mechanical energy of a state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// Kinetic energy T of (3) (J).
    pub kinetic: f64,
    /// Potential energy: elastic element + end stop + gravity (J).
    pub potential: f64,
}
