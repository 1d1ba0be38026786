//! A controller wrapper that applies each command a fixed number of control steps late: a
//! model of computation and communication delay (robustness studies). Allocation-free: the
//! pending commands live in a fixed ring buffer.

use crate::controller::{Command, Controller, Measurement, ReferenceSample};
use crate::error::{Result, VsaError};

/// Largest supported delay in control steps.
pub const MAX_DELAY_STEPS: usize = 16;

/// `Ok` when `steps` is a supported delay (0..=MAX_DELAY_STEPS), else a typed error naming
/// `delay_steps` (the single joint's and the robot's delayed controllers).
pub(crate) fn check_delay_steps(steps: usize) -> Result<()> {
    if steps > MAX_DELAY_STEPS {
        return Err(VsaError::OutOfRange {
            name: "delay_steps",
            value: steps as f64,
            min: 0.0,
            max: MAX_DELAY_STEPS as f64,
        });
    }
    Ok(())
}

/// `inner`'s commands, applied `steps` control periods late. Until the first command comes
/// due, the motor torque is zero and the adjuster holds the first set-point.
#[derive(Clone, Debug)]
pub struct Delayed<C> {
    inner: C,
    steps: usize,
    buffer: [Command; MAX_DELAY_STEPS],
    filled: usize,
    head: usize,
}

impl<C: Controller> Delayed<C> {
    /// `steps` in 0..=MAX_DELAY_STEPS (0: no delay).
    pub fn new(inner: C, steps: usize) -> Result<Self> {
        check_delay_steps(steps)?;
        Ok(Self {
            inner,
            steps,
            buffer: [Command::default(); MAX_DELAY_STEPS],
            filled: 0,
            head: 0,
        })
    }

    /// The wrapped controller.
    pub fn inner(&self) -> &C {
        &self.inner
    }
}

impl<C: Controller> Controller for Delayed<C> {
    fn step(&mut self, meas: &Measurement, reference: &ReferenceSample) -> Result<Command> {
        let now = self.inner.step(meas, reference)?;
        if self.steps == 0 {
            return Ok(now);
        }
        // The ring holds the last `steps` commands; the oldest is due now.
        let out = if self.filled < self.steps {
            Command {
                tau_theta: 0.0,
                ..now
            }
        } else {
            self.buffer[self.head]
        };
        self.buffer[self.head] = now;
        self.head = (self.head + 1) % self.steps;
        self.filled = (self.filled + 1).min(self.steps);
        Ok(out)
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

    /// Commands tau = t, so the delay is visible in the output.
    #[derive(Debug)]
    struct Clock;
    impl Controller for Clock {
        fn step(&mut self, m: &Measurement, _r: &ReferenceSample) -> Result<Command> {
            Ok(Command {
                tau_theta: m.t,
                ..Command::default()
            })
        }
    }

    #[test]
    fn commands_come_out_exactly_steps_late() {
        for steps in [0usize, 1, 3] {
            let mut d = Delayed::new(Clock, steps).unwrap();
            for k in 0..10 {
                let m = Measurement {
                    t: k as f64,
                    ..Measurement::default()
                };
                let out = d.step(&m, &ReferenceSample::default()).unwrap().tau_theta;
                let expect = if k < steps { 0.0 } else { (k - steps) as f64 };
                assert_eq!(out, expect, "steps {steps}, k {k}");
            }
        }
    }

    #[test]
    fn too_long_a_delay_is_a_typed_error() {
        let e = Delayed::new(Clock, MAX_DELAY_STEPS + 1).unwrap_err();
        assert_eq!(e.parameter(), "delay_steps");
    }
}
