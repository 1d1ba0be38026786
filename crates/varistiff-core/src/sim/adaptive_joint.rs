//! The single joint's control period under the adaptive integrator: the command held,
//! steps landing on the next control tick and on every disturbance edge inside the
//! period, end-stop and wall contacts located as events.

use super::adaptive::{Dopri5, System};
use super::config::SimConfig;
use super::disturbance::ExternalTorque;
use super::integrator::N;
use super::runner::check_bounds;
use crate::dynamics::{Inputs, Plant, State};
use crate::error::Result;

/// The joint's augmented right-hand side with the inputs held (tau_ext follows the
/// disturbance), its contact events and its per-step checks.
pub(crate) struct JointSystem<'a> {
    pub plant: &'a Plant,
    pub inputs: Inputs,
    pub dist: ExternalTorque,
    pub config: &'a SimConfig,
    pub in_stop: bool,
    pub end_stop_hits: u32,
}

#[inline]
pub(crate) fn state_of(y: &[f64]) -> State {
    State {
        theta: y[0],
        q: y[1],
        sigma: y[2],
        dtheta: y[3],
        dq: y[4],
        dsigma: y[5],
    }
}

/// The derivative as the augmented 8-vector.
pub(crate) fn augmented(d: &crate::dynamics::StateDerivative) -> [f64; N] {
    [
        d.dtheta,
        d.dq,
        d.dsigma,
        d.ddtheta,
        d.ddq,
        d.ddsigma,
        d.power_diss,
        d.power_in,
    ]
}

/// The joint's augmented right-hand side (state, E_diss, W_in) at time `t` with the
/// command `inputs` held and tau_ext from the disturbance `dist`: the one every joint
/// integrator steps (the runner's fixed steps, the stepped plant, the adaptive pair).
#[inline]
pub(crate) fn joint_rhs(
    plant: &Plant,
    dist: &ExternalTorque,
    inputs: &Inputs,
    t: f64,
    y: &[f64],
    out: &mut [f64],
) -> Result<()> {
    let s = state_of(y);
    let inputs = Inputs {
        tau_ext: dist.torque(t, s.q, s.dq),
        ..*inputs
    };
    let d = plant.derivative(&s, &inputs)?;
    out.copy_from_slice(&augmented(&d));
    Ok(())
}

impl System for JointSystem<'_> {
    fn rhs(&mut self, t: f64, y: &[f64], out: &mut [f64]) -> Result<()> {
        joint_rhs(self.plant, &self.dist, &self.inputs, t, y, out)
    }

    fn n_events(&self) -> usize {
        if self.dist.wall_penetration(0.0).is_some() {
            2
        } else {
            1
        }
    }

    #[inline]
    fn event(&mut self, i: usize, y: &[f64]) -> f64 {
        if i == 0 {
            self.plant.end_stop_penetration(&state_of(y))
        } else {
            self.dist.wall_penetration(y[1]).unwrap_or(-1.0)
        }
    }

    fn accepted(&mut self, t: f64, y: &[f64]) -> Result<()> {
        let engaged = self.plant.end_stop_engaged(&state_of(y));
        self.accepted_with(t, y, engaged)
    }

    #[inline]
    fn accepted_at(&mut self, t: f64, y: &[f64], events: u64) -> Result<()> {
        // event 0 is the end stop's penetration: its bit is `end_stop_engaged`
        self.accepted_with(t, y, events & 1 != 0)
    }
}

impl JointSystem<'_> {
    /// [`System::accepted`] with the end stop's engagement at `y` known.
    #[inline]
    fn accepted_with(&mut self, t: f64, y: &[f64], engaged: bool) -> Result<()> {
        let s = state_of(y);
        if !within_bounds(&s, self.config) {
            if let Some(e) = check_bounds(&s, self.config, t) {
                return Err(e);
            }
        }
        if engaged && !self.in_stop {
            self.end_stop_hits += 1;
        }
        self.in_stop = engaged;
        Ok(())
    }
}

/// True when `s` is finite and within `config.bounds`: [`check_bounds`] would find nothing
/// (its fast path, one branch; on false `check_bounds` names the first violation).
#[inline]
fn within_bounds(s: &State, config: &SimConfig) -> bool {
    let b = &config.bounds;
    let ok = |v: f64, max: f64| v.is_finite() & (v.abs() <= max);
    ok(s.theta, b.max_angle)
        & ok(s.q, b.max_angle)
        & ok(s.dtheta, b.max_rate)
        & ok(s.dq, b.max_rate)
        & s.sigma.is_finite()
        & s.dsigma.is_finite()
}

/// Integrates one control period from `t` to `t_next` (the next tick) with the command
/// held; `d_tick` is the derivative at the tick under these inputs (reused as the first
/// stage). Returns the accepted steps; on an error the state is the last accepted one.
/// The end-stop count is `sys.end_stop_hits`.
pub(crate) fn advance_period(
    sys: &mut JointSystem<'_>,
    dopri: &mut Dopri5<[f64; N]>,
    t: f64,
    t_next: f64,
    y: &mut [f64; N],
    d_tick: &[f64; N],
) -> Result<u64> {
    let accepted0 = dopri.work.accepted;
    dopri.set_derivative(d_tick);
    let mut tc = t;
    // the two edges in total order (NaN, none, last), without a sort call
    let [a, b] = sys.dist.edges();
    let edges = if b.total_cmp(&a).is_lt() {
        [b, a]
    } else {
        [a, b]
    };
    let r = (|| {
        for e in edges {
            if e > tc && e < t_next {
                dopri.advance(sys, &mut tc, e, y)?;
                // the torque (or its slope) jumps here
                dopri.invalidate();
            }
        }
        dopri.advance(sys, &mut tc, t_next, y)
    })();
    r.map(|_| dopri.work.accepted - accepted0)
}
