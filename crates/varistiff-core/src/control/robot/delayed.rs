//! A robot controller's motor torques applied a fixed number of control steps late, the
//! robot's counterpart of [`crate::delay::Delayed`] (robustness studies). Allocation-free
//! in `step`: the pending torques live in a ring allocated once.

use super::controller::{RigidTerms, RobotCommand, RobotController, RobotMeasurement};
use crate::controller::ReferenceSample;
use crate::delay::check_delay_steps;
use crate::error::Result;

/// `inner`'s motor torques, applied `steps` control periods late (the other command fields,
/// set-points and logs, are the current ones). Until the first torques come due, the motor
/// torque is zero, as the single joint's [`crate::delay::Delayed`].
pub struct RobotDelayed<C> {
    inner: C,
    steps: usize,
    /// `steps` rows of n torques.
    ring: Vec<f64>,
    filled: usize,
    head: usize,
}

impl<C: RobotController> RobotDelayed<C> {
    /// `steps` in 0..=[`crate::delay::MAX_DELAY_STEPS`] (0: no delay), `n` joints.
    pub fn new(inner: C, n: usize, steps: usize) -> Result<Self> {
        check_delay_steps(steps)?;
        Ok(Self {
            inner,
            steps,
            ring: vec![0.0; steps * n],
            filled: 0,
            head: 0,
        })
    }
}

impl<C: RobotController> RobotDelayed<C> {
    /// Swaps the command's torques for those due now.
    fn delay(&mut self, cmd: &mut RobotCommand) -> Result<()> {
        if self.steps == 0 {
            return Ok(());
        }
        let n = cmd.tau_theta.len();
        let row = &mut self.ring[self.head * n..(self.head + 1) * n];
        for (slot, tau) in row.iter_mut().zip(cmd.tau_theta.iter_mut()) {
            let due = if self.filled < self.steps { 0.0 } else { *slot };
            *slot = *tau;
            *tau = due;
        }
        self.head = (self.head + 1) % self.steps;
        self.filled = (self.filled + 1).min(self.steps);
        Ok(())
    }
}

impl<C: RobotController> RobotController for RobotDelayed<C> {
    fn step(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        self.inner.step(meas, reference, cmd)?;
        self.delay(cmd)
    }

    fn step_with_terms(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        terms: &RigidTerms<'_>,
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        self.inner.step_with_terms(meas, reference, terms, cmd)?;
        self.delay(cmd)
    }

    fn joint_torque_sensor(&mut self) -> Option<&mut [f64]> {
        self.inner.joint_torque_sensor()
    }

    fn reset(&mut self) {
        self.inner.reset();
        self.filled = 0;
        self.head = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delay::MAX_DELAY_STEPS;

    /// Torques tau_i = t + i, so the delay is visible.
    struct Clock;
    impl RobotController for Clock {
        fn step(
            &mut self,
            meas: &RobotMeasurement<'_>,
            _: &[ReferenceSample],
            cmd: &mut RobotCommand,
        ) -> Result<()> {
            for (i, t) in cmd.tau_theta.iter_mut().enumerate() {
                *t = meas.t + i as f64;
            }
            Ok(())
        }
    }

    #[test]
    fn torques_come_due_steps_later_and_zero_before() {
        let z = [0.0; 2];
        let mut c = RobotDelayed::new(Clock, 2, 2).unwrap();
        let mut cmd = RobotCommand::zeros(2);
        let mut out = Vec::new();
        for k in 0..5 {
            let meas = RobotMeasurement {
                t: k as f64,
                theta: &z,
                dtheta: &z,
                q: &z,
                dq: &z,
                sigma: &z,
            };
            c.step(&meas, &[ReferenceSample::default(); 2], &mut cmd)
                .unwrap();
            out.push(cmd.tau_theta.clone());
        }
        assert_eq!(out[0], vec![0.0, 0.0]);
        assert_eq!(out[1], vec![0.0, 0.0]);
        assert_eq!(out[2], vec![0.0, 1.0]);
        assert_eq!(out[4], vec![2.0, 3.0]);
        assert!(RobotDelayed::new(Clock, 2, MAX_DELAY_STEPS + 1).is_err());
    }
}
